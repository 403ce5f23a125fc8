// eslint for the console (web/js: ES modules for the browser) and the browser tests' scripts.
// eslint and its packages are the browser tests' (tests/web/package.json, installed by
// tests/web/setup.sh), so they are found from there. Run: ctest -R web_lint, or
//   node tests/web/node_modules/eslint/bin/eslint.js web/js tests/web
import { createRequire } from 'node:module';

const require = createRequire(new URL('./tests/web/package.json', import.meta.url));
const js = require('@eslint/js');
const globals = require('globals');

export default [
  { ignores: ['**/node_modules/'] },
  js.configs.recommended,
  {
    languageOptions: { ecmaVersion: 2022, sourceType: 'module' },
    rules: {
      // An unused argument names what a callback receives, and `const { a, ...rest } = o` leaves
      // `a` out on purpose; other unused names are mistakes.
      'no-unused-vars': ['error', { args: 'none', caughtErrors: 'none', ignoreRestSiblings: true }],
      eqeqeq: ['error', 'always'],
      'no-var': 'error',
      'prefer-const': 'error',
    },
  },
  { files: ['web/js/**/*.js'], languageOptions: { globals: globals.browser } },
  { files: ['tests/web/**/*.mjs'], languageOptions: { globals: { ...globals.node, ...globals.browser } } },
];
