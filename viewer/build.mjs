// Bundles the page's script (src/view.js with three.js and the KHR_animation_pointer plugin from
// node_modules, as package-lock.json pins them) into one file, and copies their licences beside
// it: maxpath/view/assets/{viewer.js,LICENSES.txt}. Run by the Python build (setup.py) after
// `npm ci`; the output is package data, never committed.
// Usage: node build.mjs OUT_DIR DIGEST
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import * as esbuild from 'esbuild';

const here = path.dirname(fileURLToPath(import.meta.url));
const out = path.resolve(process.argv[2] || path.join(here, '..', 'maxpath', 'view', 'assets'));
fs.mkdirSync(out, { recursive: true });

// the digest of the inputs (maxpath/view/bundle.py computes it): written in the bundle's first
// line, so that the test suite can tell a bundle built from other sources
const digest = process.argv[3] || 'unknown';
if (!/^[0-9a-f]{64}$|^unknown$/.test(digest)) throw new Error(`not a digest: ${digest}`);

const result = await esbuild.build({
  entryPoints: [path.join(here, 'src', 'view.js')],
  bundle: true,
  format: 'iife',
  target: ['es2020', 'chrome111', 'firefox115', 'safari16.4'],
  minify: true,
  legalComments: 'eof',
  write: false,
  logLevel: 'warning',
});
const pkg = (name) => JSON.parse(fs.readFileSync(path.join(here, 'node_modules', name, 'package.json'), 'utf8'));
const three = pkg('three');
const pointer = pkg('@needle-tools/three-animation-pointer');
const header = `/* maxpath view ${digest} | three.js ${three.version} (MIT), ` +
  `@needle-tools/three-animation-pointer ${pointer.version} (MIT): see LICENSES.txt */\n`;
// the bundle goes inline in an HTML <script>: no "</script" may appear in it
const code = result.outputFiles[0].text.replace(/<\/(script)/gi, '<\\/$1');
fs.writeFileSync(path.join(out, 'viewer.js'), header + code);
const licence = (name, file) => fs.readFileSync(path.join(here, 'node_modules', name, file), 'utf8').trim();
fs.writeFileSync(path.join(out, 'LICENSES.txt'), [
  'The page `maxpath view` writes contains these packages, bundled when maxpath was built.',
  '',
  `== three.js ${three.version} (npm: three) ==`, licence('three', 'LICENSE'), '',
  `== @needle-tools/three-animation-pointer ${pointer.version} ==`,
  licence('@needle-tools/three-animation-pointer', 'LICENSE.md'), '',
].join('\n'));
console.log(`built ${path.join(out, 'viewer.js')}`);
