// Opens coplan-foxglove's page in headless Chromium (Debian's, driven by playwright-core), waits
// for its map, and takes a screenshot: node page.cjs URL OUT.png OUT.json FRAMES
// OUT.json: the map canvas's box in the screenshot and the page's counts when it was taken.
"use strict";
const fs = require("fs");
const { chromium } = require("playwright-core");

async function main() {
  const [url, png, out, frames] = process.argv.slice(2);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync"],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 640 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(url);
    if (process.env.PAGE_READY_FILE) fs.writeFileSync(process.env.PAGE_READY_FILE, "");
    await page.waitForFunction((n) => Number(document.body.dataset.frames) >= n, Number(frames), { timeout: 60000 });
    await page.screenshot({ path: png });
    const box = await page.locator("#map").boundingBox();
    const counts = await page.evaluate(() => ({ ...document.body.dataset, status: document.getElementById("status").textContent }));
    fs.writeFileSync(out, JSON.stringify({ box, counts, errors }));
  } finally {
    await browser.close();
  }
}
main().catch((e) => { console.error(`page.cjs: ${e.stack || e}`); process.exit(1); });
