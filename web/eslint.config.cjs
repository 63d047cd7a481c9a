// ESLint (flat config): the recommended rules over the front end (browser ES modules), the
// build script and the tests (node; the browser tests' page.evaluate callbacks run in the page).
// CommonJS so that `require` also finds the packages through NODE_PATH, as in the build folder's
// BUILD/web/deps/node_modules (scripts/check_web.sh), not only in web/node_modules.
const js = require('@eslint/js');
const globals = require('globals');

module.exports = [
  { ignores: ['dist/', 'node_modules/'] },
  js.configs.recommended,
  {
    files: ['src/**/*.js', 'tests/unit/**/*.js'],
    languageOptions: { ecmaVersion: 2022, sourceType: 'module', globals: globals.browser },
  },
  {
    files: ['tests/unit/**/*.js'],
    languageOptions: { globals: globals.node },
  },
  {
    files: ['**/*.cjs'],
    languageOptions: {
      ecmaVersion: 2022,
      sourceType: 'commonjs',
      globals: { ...globals.node, ...globals.browser },
    },
  },
];
