// Headless chromium (software WebGL) on `cloudforge view FILE`: time to the first frame with
// points, time until the LOD stream settles, then the frame time while orbiting 360 degrees in
// 10-degree steps, and the bytes moved over the network. Prints one JSON line.
// usage: NODE_PATH=build/web/deps/node_modules node bench/viewer_orbit.cjs --cli build/cloudforge --file F.pcd
const path = require("path");
const { option, openViewer } = require(path.join(__dirname, "viewer_page.cjs"));

async function main() {
  const cli = option("cli");
  const file = option("file");
  const extra = option("budget") ? ["--point-budget", option("budget")] : [];
  const { page, launched, urlS, start, bytes, close } = await openViewer(cli, [
    "view",
    file,
    "--port",
    "0",
    ...extra,
  ]);
  try {
    await page.waitForFunction(
      () => {
        const v = window.cloudforge && window.cloudforge.viewer;
        return (
          v && v.layers[0] && v.layers[0].loadedNodes() > 0 && v.frames > 0
        );
      },
      null,
      { timeout: 600000, polling: "raf" },
    );
    const firstFrameS = (Date.now() - start) / 1000;
    const bytesAtFirstFrame = bytes();
    await page.waitForFunction(
      () => window.cloudforge.viewer.layers[0].inFlight === 0,
      null,
      {
        timeout: 600000,
        polling: 200,
      },
    );
    const settledS = (Date.now() - start) / 1000;
    const bytesSettled = bytes();
    const orbit = await page.evaluate(() => {
      const v = window.cloudforge.viewer;
      const gl = v.renderer.getContext();
      const pixel = new Uint8Array(4);
      const target = v.controls.target.clone();
      const offset = v.camera.position.clone().sub(target);
      const times = [];
      for (let step = 1; step <= 36; step++) {
        const t0 = performance.now();
        offset.applyAxisAngle(
          { x: 0, y: 0, z: 1, isVector3: true },
          Math.PI / 18,
        );
        v.camera.position.copy(target).add(offset);
        v.camera.lookAt(target);
        v.render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel); // waits for the frame
        times.push(performance.now() - t0);
      }
      times.sort((a, b) => a - b);
      return {
        median_ms: times[18],
        p90_ms: times[32],
        shown_points: v.layers[0].shown,
        loaded_nodes: v.layers[0].loadedNodes(),
      };
    });
    await page.waitForTimeout(2000); // nodes the orbit asked for
    console.log(
      JSON.stringify({
        launch_to_url_s: urlS,
        first_frame_s: firstFrameS, // from opening the page
        launch_to_first_frame_s: (start - launched) / 1000 + firstFrameS,
        bytes_first_frame: bytesAtFirstFrame,
        settled_s: settledS,
        bytes_settled: bytesSettled,
        orbit_frame_median_ms: Math.round(orbit.median_ms),
        orbit_frame_p90_ms: Math.round(orbit.p90_ms),
        shown_points: orbit.shown_points,
        loaded_nodes: orbit.loaded_nodes,
        bytes_after_orbit: bytes(),
      }),
    );
  } finally {
    await close();
  }
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
