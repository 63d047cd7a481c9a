// What the viewer benches share: their --options, and `cloudforge ARGS` served to a headless
// chromium page (1280x720) that counts the bytes it receives.
const path = require("path");
const { startServer, stopServer, launchBrowser } = require(
  path.join(__dirname, "..", "web", "tests", "harness.cjs"),
);

function option(name, fallback = null) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
}

// Starts the server, then the page at its URL. Returns { page, launched, urlS (launch to URL), start
// (when the page began loading), bytes() (received so far), close() }.
async function openViewer(cli, args) {
  const launched = Date.now();
  const server = await startServer(cli, args, 600000);
  const urlS = (Date.now() - launched) / 1000;
  const browser = await launchBrowser();
  const close = async () => {
    await browser.close();
    await stopServer(server);
  };
  try {
    const page = await browser.newPage({
      viewport: { width: 1280, height: 720 },
    });
    const cdp = await page.context().newCDPSession(page);
    await cdp.send("Network.enable");
    let bytes = 0;
    cdp.on("Network.loadingFinished", (e) => (bytes += e.encodedDataLength));
    const start = Date.now();
    await page.goto(server.url);
    return { page, launched, urlS, start, bytes: () => bytes, close };
  } catch (e) {
    await close();
    throw e;
  }
}

module.exports = { option, openViewer };
