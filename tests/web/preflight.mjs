// What the browser tests need before they start: the npm packages of tests/web/setup.sh and a
// chromium. Imports neither, so it can say what is missing.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const CHROMIUM = process.env.SEMVTR_CHROMIUM || '/usr/bin/chromium';

// Exits 1 without the packages, 77 (skipped) without the browser.
export function checkPrerequisites(what) {
  const here = path.dirname(fileURLToPath(import.meta.url));
  if (!fs.existsSync(path.join(here, 'node_modules', 'playwright-core'))) {
    console.log(`${what}: npm packages missing; run \`bash tests/web/setup.sh\` first`);
    process.exit(1);
  }
  if (!fs.existsSync(CHROMIUM)) {
    console.log(`${what} skipped: no browser at ${CHROMIUM} (install chromium)`);
    process.exit(77);
  }
}
