// Headless chromium (software WebGL) on `cloudforge view MESH` for a big grid mesh written under
// $TMPDIR (removed afterwards): from page load to the first frame with the mesh, the bytes moved
// by then, and until the full mesh is shown; once with the coarse mesh first (the default face
// budget) and once sent whole (--face-budget 2^31: the viewer before streaming). One JSON line
// each.
// usage: NODE_PATH=build/web/deps/node_modules node bench/viewer_mesh_first_frame.cjs \
//          --cli build/cloudforge [--faces 5000000]
const fs = require("fs");
const os = require("os");
const path = require("path");
const tests = path.join(__dirname, "..", "web", "tests");
const { writeGridMesh } = require(path.join(tests, "big_mesh.cjs"));
const { option, openViewer } = require(path.join(__dirname, "viewer_page.cjs"));

async function measure(cli, file, budget) {
  const { page, urlS, start, bytes, close } = await openViewer(cli, [
    "view",
    file,
    "--face-budget",
    String(budget),
  ]);
  try {
    const drawn = (level) => {
      const l = window.cloudforge && window.cloudforge.viewer.layers[0];
      return (
        l &&
        l.levels.some(
          (x) => (level === "any" || x.level === level) && x.frames >= 1,
        )
      );
    };
    const wait = { timeout: 600000, polling: "raf" };
    await page.waitForFunction(drawn, "any", wait);
    const firstFrameS = (Date.now() - start) / 1000;
    const bytesAtFirstFrame = bytes();
    const first = await page.evaluate(
      () => window.cloudforge.viewer.layers[0].levels[0],
    );
    await page.waitForFunction(drawn, "full", wait);
    const fullS = (Date.now() - start) / 1000;
    // One frame's time with the full mesh (software GL: what each orbit step costs); reading a
    // pixel back waits for the frame to be drawn.
    const frameMs = await page.evaluate(() => {
      const v = window.cloudforge.viewer;
      const gl = v.renderer.getContext();
      const px = new Uint8Array(4);
      const t0 = performance.now();
      for (let i = 0; i < 3; ++i) {
        v.camera.position.applyAxisAngle(v.camera.up, 0.2);
        v.camera.lookAt(v.controls.target);
        v.render();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      }
      return (performance.now() - t0) / 3;
    });
    return {
      face_budget: budget,
      url_s: urlS,
      first_frame_s: firstFrameS,
      first_frame_level: first.level,
      first_frame_triangles: first.triangles,
      bytes_at_first_frame: bytesAtFirstFrame,
      full_mesh_s: fullS,
      bytes_total: bytes(),
      full_frame_ms: frameMs,
    };
  } finally {
    await close();
  }
}

async function main() {
  const cli = option("cli");
  const faces = Number(option("faces", 5000000));
  const n = Math.round(Math.sqrt(faces / 2)) + 1;
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "cloudforge-mesh-bench-"));
  try {
    const file = path.join(dir, "grid.ply");
    const mesh = writeGridMesh(file, n);
    console.log(
      JSON.stringify({
        ...mesh,
        bytes: fs.statSync(file).size,
        cores: os.cpus().length,
      }),
    );
    for (const budget of [2 ** 31, 500000]) {
      console.log(JSON.stringify(await measure(cli, file, budget)));
    }
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
