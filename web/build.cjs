// Bundles web/src into the folder given as the first argument (app.js, index.html, style.css,
// schema/run_events.schema.json).
// Run by CMake with NODE_PATH pointing at the build folder's node_modules.
const path = require('path');
const fs = require('fs');
const esbuild = require('esbuild');

const out = path.resolve(process.argv[2] || 'dist');
const src = path.join(__dirname, 'src');
fs.mkdirSync(out, { recursive: true });
esbuild.buildSync({
  entryPoints: [path.join(src, 'main.js')],
  bundle: true,
  format: 'esm',
  target: 'es2020',
  minify: true,
  sourcemap: true,
  outfile: path.join(out, 'app.js'),
  nodePaths: (process.env.NODE_PATH || '').split(path.delimiter).filter(Boolean),
  logLevel: 'warning',
});
for (const file of ['index.html', 'style.css']) {
  fs.copyFileSync(path.join(src, file), path.join(out, file));
}
// The run-event schema (also bundled into app.js), served for tools that read the event stream.
fs.mkdirSync(path.join(out, 'schema'), { recursive: true });
fs.copyFileSync(
  path.join(__dirname, 'schema', 'run_events.schema.json'),
  path.join(out, 'schema', 'run_events.schema.json'),
);
