// Open a flyby report page in headless Chromium (Debian's, through
// playwright-core) from file://, as a user would, and report what it shows.
//
// Usage: node check_report.mjs PAGE.html FRAME OUT_DIR
//
// Prints one JSON object: the console's errors and warnings, the frame count,
// fps and verdicts the DOM names, the frames shown before and after a click
// on the scrub bar and an arrow key, the load time, and writes into OUT_DIR
// look_FRAME.png (the through-the-camera view at FRAME, silhouette mode, at
// the frame's pixel size), laptop.png and phone.png (the whole page).
import { createRequire } from 'node:module';
import { pathToFileURL } from 'node:url';
import path from 'node:path';

// playwright-core from NODE_PATH or the working folder's node_modules, as require finds it.
const require = createRequire(process.cwd() + '/');
const { chromium } = require('playwright-core');

const [page_file, frameArg, outDir] = process.argv.slice(2);
const url = pathToFileURL(path.resolve(page_file)).href;
const frame = parseInt(frameArg, 10);
const browser = await chromium.launch({
  executablePath: process.env.FLYBY_CHROMIUM || '/usr/bin/chromium',
  // WebGL without a GPU: SwiftShader through ANGLE.
  args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox'],
});
const messages = [];
async function open(viewport, query) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1 });
  const page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') messages.push(`${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => messages.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => messages.push(`requestfailed: ${r.url()}`));
  const start = Date.now();
  await page.goto(url + query);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 20000 });
  return { page, context, loadMs: Date.now() - start };
}

const result = {};
{
  const { page, context, loadMs } = await open({ width: 1366, height: 768 }, '');
  result.load_ms = loadMs;
  result.ready_ms = Number(await page.getAttribute('body', 'data-ready-ms'));
  result.frames = await page.getAttribute('#summary', 'data-frames');
  result.fps = await page.getAttribute('#summary', 'data-fps');
  result.summary = await page.textContent('#summary');
  result.verdicts = await page.$$eval('#verdicts li', (lis) => lis.map((li) => li.textContent));
  const shown = async () => ({
    label: await page.getAttribute('#frame-label', 'data-frame'),
    img: await page.getAttribute('#frame-img', 'data-frame'),
    src: await page.getAttribute('#frame-img', 'src'),
  });
  result.before = await shown();
  const box = await page.locator('#scrub').boundingBox();
  await page.mouse.click(box.x + box.width * 0.75, box.y + box.height / 2);
  result.after_click = await shown();
  await page.keyboard.press('ArrowRight');
  result.after_arrow = await shown();
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(outDir, 'laptop.png'), fullPage: true });
  await context.close();
}
{
  const { page, context } = await open({ width: 390, height: 844 }, '');
  result.phone_overflow = await page.evaluate(() => document.documentElement.scrollWidth > window.innerWidth);
  await page.screenshot({ path: path.join(outDir, 'phone.png'), fullPage: true });
  await context.close();
}
{
  const { page, context } = await open({ width: 1600, height: 1000 }, `?silhouette&frame=${frame}`);
  result.look_frame = await page.getAttribute('#frame-label', 'data-frame');
  await page.locator('#look-canvas').screenshot({ path: path.join(outDir, `look_${frame}.png`) });
  await context.close();
}
result.console = messages;
await browser.close();
console.log(JSON.stringify(result));
