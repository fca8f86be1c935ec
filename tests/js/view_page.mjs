// Play pages `maxpath view` wrote in the system's headless Chromium (playwright-core, no browser
// download) with every network request blocked, and report what each page did.
// Usage: node view_page.mjs CHROMIUM JOBS_JSON   (prints one JSON result per job, as a list)
// A job: {"page": "/abs/p.html", "check": true}               -> the #check JSON
//        {"page": ..., "steps": [{"frame": k} | {"key": "ArrowRight"} | {"through": name|null}
//          | {"view": "top"} | {"select": name} | {"worst": true} | {"screenshot": path}]}
//          -> after each step: the page's state (frame, render camera) and matrices
// Every job's result lists the requests the page attempted (other than the page itself), its
// console errors and its uncaught exceptions: a page that works offline has none of them.
import fs from 'node:fs';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const [executable, jobsFile] = process.argv.slice(2);
const jobs = JSON.parse(fs.readFileSync(jobsFile, 'utf8'));

const browser = await chromium.launch({
  executablePath: executable,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    // belt and braces: no name resolves, no proxy answers
    '--host-resolver-rules=MAP * ~NOTFOUND', '--proxy-server=127.0.0.1:9', '--proxy-bypass-list=<-loopback>'],
});
const results = [];
try {
  for (const job of jobs) {
    const context = await browser.newContext({ viewport: { width: 1400, height: 850 }, deviceScaleFactor: 1 });
    const page = await context.newPage();
    const url = pathToFileURL(job.page).href + (job.check ? '#check' : '');
    const out = { page: job.page, requests: [], console_errors: [], page_errors: [], states: [] };
    // every request but the page's own document is refused, and recorded
    await context.route('**/*', (route) => {
      const u = route.request().url();
      if (u.split('#')[0] === url.split('#')[0]) return route.continue();
      out.requests.push(u);
      return route.abort('blockedbyclient');
    });
    page.on('request', (r) => {
      const u = r.url();
      if (u.split('#')[0] !== url.split('#')[0] && !out.requests.includes(u)) out.requests.push(u);
    });
    page.on('console', (m) => { if (m.type() === 'error') out.console_errors.push(m.text()); });
    page.on('pageerror', (e) => out.page_errors.push(String(e)));
    const t0 = Date.now();
    await page.goto(url, { waitUntil: 'load', timeout: 120000 });
    if (job.check) {
      await page.waitForFunction(() => {
        const pre = document.getElementById('maxpath-check');
        return pre && pre.textContent.length > 0;
      }, null, { timeout: 120000 });
      out.check = JSON.parse(await page.$eval('#maxpath-check', (e) => e.textContent));
    } else {
      await page.waitForFunction(() => document.body.dataset.ready === 'true' || !document.getElementById('maxpath-error').hidden,
        null, { timeout: 120000 });
    }
    out.load_ms = Date.now() - t0;
    for (const step of job.steps || []) {
      if ('frame' in step) await page.evaluate((k) => window.maxpathView.setFrame(k), step.frame);
      if ('key' in step) await page.keyboard.press(step.key);
      if ('through' in step) await page.selectOption('#maxpath-through', step.through === null ? '' : { label: step.through });
      if ('view' in step) await page.click(`#maxpath-view-${step.view}`);
      if ('select' in step) await page.click(`#maxpath-objects li:has(span.name:text-is("${step.select}")) span.name`);
      if ('frameSelection' in step) await page.click('#maxpath-frame-sel');
      if ('worst' in step) await page.click('#maxpath-worst');
      if ('timeUpdate' in step) {
        out.update_ms = await page.evaluate((n) => window.maxpathView.timeFrames(n), step.timeUpdate);
      }
      if ('screenshot' in step) {
        await page.screenshot({ path: step.screenshot });
        continue;
      }
      out.states.push(await page.evaluate(() => window.maxpathView.state()));
    }
    results.push(out);
    await context.close();
  }
} finally {
  await browser.close();
}
process.stdout.write(JSON.stringify(results));
