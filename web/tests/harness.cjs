// Shared by the browser tests: arguments, the cloudforge server process, headless chromium
// (Debian's, software WebGL) and small assertions. Exit code 77 tells CTest to report SKIP.
const { spawn, execFileSync } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

const SKIP = 77;

function args() {
  const out = { cli: null, artifacts: path.resolve('browser-artifacts') };
  const argv = process.argv.slice(2);
  for (let i = 0; i < argv.length; i += 2) out[argv[i].replace(/^--/, '')] = argv[i + 1];
  if (!out.cli) throw new Error('usage: --cli PATH/TO/cloudforge [--artifacts DIR]');
  fs.mkdirSync(out.artifacts, { recursive: true });
  return out;
}

function chromiumPath() {
  for (const p of [process.env.CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser']) {
    if (p && fs.existsSync(p)) return p;
  }
  return null;
}

function tempDir(name) {
  return fs.mkdtempSync(path.join(os.tmpdir(), `cloudforge-${name}-`));
}

function run(cli, ...argv) {
  return execFileSync(cli, argv, { encoding: 'utf8' });
}

// Starts `cloudforge ARGS...` and resolves {url, printed, proc} once it prints its URL.
function startServer(cli, argv, timeoutMs = 60000) {
  return new Promise((resolve, reject) => {
    // No LOD cache files beside the clouds (they may be shared, read-only data).
    const env = { ...process.env, CLOUDFORGE_LOD_CACHE: process.env.CLOUDFORGE_LOD_CACHE || 'off' };
    const proc = spawn(cli, argv, { stdio: ['ignore', 'pipe', 'pipe'], env });
    let out = '',
      err = '';
    const timer = setTimeout(() => {
      proc.kill('SIGKILL');
      reject(new Error(`no URL from cloudforge ${argv.join(' ')}:\n${out}\n${err}`));
    }, timeoutMs);
    proc.stdout.on('data', (d) => {
      out += d;
      // serve prints the editor's token in the URL (?token=): `url` is the address without it.
      const m = out.match(/(http:\/\/[^\s?]+\/)(\?\S*)? \(Ctrl-C/);
      if (m) {
        clearTimeout(timer);
        const printed = m[1] + (m[2] || '');
        resolve({ url: m[1], printed, proc, output: () => out, errors: () => err });
      }
    });
    proc.stderr.on('data', (d) => {
      err += d;
    });
    proc.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`cloudforge exited ${code}:\n${out}\n${err}`));
    });
  });
}

// Stops a server with Ctrl-C and resolves its exit code.
function stopServer(server) {
  return new Promise((resolve) => {
    server.proc.removeAllListeners('exit');
    if (server.proc.exitCode !== null) return resolve(server.proc.exitCode);
    server.proc.on('exit', (code) => resolve(code));
    server.proc.kill('SIGINT');
  });
}

async function launchBrowser() {
  const { chromium } = require('playwright-core');
  return chromium.launch({
    executablePath: chromiumPath(),
    headless: true,
    // Software WebGL (SwiftShader): CI machines have no GPU.
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--enable-unsafe-swiftshader',
      '--use-angle=swiftshader',
    ],
  });
}

async function openPage(browser, url, viewport = { width: 1000, height: 640 }) {
  const page = await browser.newPage({
    viewport,
    acceptDownloads: true,
  });
  const log = [];
  page.on('console', (m) => log.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => log.push(`pageerror: ${e.message}`));
  page.consoleLog = log;
  await page.goto(url);
  await page.waitForFunction(() => window.cloudforge && window.cloudforge.ready, null, {
    timeout: 120000,
  });
  return page;
}

function check(condition, message) {
  if (!condition) throw new Error(`check failed: ${message}`);
  console.log(`ok: ${message}`);
}

// Runs `body`; prints failures with the page's console; exits 0, 1 or 77 (no chromium).
async function main(name, body) {
  if (!chromiumPath()) {
    console.log(`SKIP ${name}: chromium is not installed (scripts/setup.sh installs it)`);
    process.exit(SKIP);
  }
  const opts = args();
  let browser = null;
  const servers = [];
  const context = {
    opts,
    start: async (argv) => {
      const s = await startServer(opts.cli, argv);
      servers.push(s);
      return s;
    },
    stop: async (s) => {
      servers.splice(servers.indexOf(s), 1);
      return stopServer(s);
    },
    browser: async () => (browser ||= await launchBrowser()),
    pages: [],
  };
  let code = 0;
  try {
    await body(context);
    console.log(`PASS ${name}`);
  } catch (e) {
    console.error(`FAIL ${name}: ${e.stack || e}`);
    for (const page of context.pages) console.error(page.consoleLog.join('\n'));
    for (const s of servers) console.error(s.output(), s.errors());
    code = 1;
  } finally {
    if (browser) await browser.close();
    for (const s of servers) await stopServer(s);
  }
  process.exit(code);
}

module.exports = {
  main,
  check,
  openPage,
  run,
  tempDir,
  chromiumPath,
  launchBrowser,
  startServer,
  stopServer,
};
