// A Foxglove client of coplan-foxglove, written against @foxglove/ws-protocol's FoxgloveClient
// (not code of coplan): node live.cjs URL OUT.json [--stall FILE | --all]
// Subscribes to /map, /scene and /theta (--all: to every channel), decodes every message, and when
// the server closes writes the counts and the last message of each JSON channel (the map's fields
// decoded to numbers) to OUT.
// --stall FILE: subscribes to every channel, then stops reading (its event loop held, so its socket's
// buffers fill) until FILE exists (a stalled client).
"use strict";
const fs = require("fs");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const [url, out, flag, stallUntil] = process.argv.slice(2);
const stall = flag === "--stall";
const all = flag === "--all";
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const wanted = ["/map", "/scene", "/theta"];
const byTopic = {};  // topic -> {count, last}
const subTopic = {};
const decoder = new TextDecoder();

function decodeGrid(g) {
  const bytes = Buffer.from(g.data, "base64");
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const cells = bytes.length / g.cell_stride;
  const fields = {};
  for (const f of g.fields) {
    if (f.type !== 7) throw new Error(`field ${f.name}: type ${f.type}, expected FLOAT32 (7)`);
    fields[f.name] = [];
    for (let i = 0; i < cells; ++i) fields[f.name].push(view.getFloat32(i * g.cell_stride + f.offset, true));
  }
  return { column_count: g.column_count, rows: bytes.length / g.row_stride, pose: g.pose, cell_size: g.cell_size, fields };
}

client.on("advertise", (channels) => {
  for (const ch of channels) {
    if (!stall && !all && !wanted.includes(ch.topic)) continue;
    subTopic[client.subscribe(ch.id)] = ch.topic;
    byTopic[ch.topic] = { count: 0, last: null, encoding: ch.encoding, schemaName: ch.schemaName };
  }
  if (stall)
    setTimeout(() => {  // once the subscriptions are out: read nothing more, the server's queue grows
      while (!fs.existsSync(stallUntil)) Atomics.wait(new Int32Array(new SharedArrayBuffer(4)), 0, 0, 50);
    }, 500);
});
client.on("message", ({ subscriptionId, data }) => {
  const topic = subTopic[subscriptionId];
  const t = byTopic[topic];
  t.count += 1;
  if (t.encoding !== "json") return;
  const msg = JSON.parse(decoder.decode(data));
  t.last = topic === "/map" ? decodeGrid(msg) : msg;
});
let statusErrors = 0;
client.on("status", (s) => { if (s.level === 2) statusErrors += 1; });
client.on("error", (e) => { console.error(`live.cjs: ${e}`); });
client.on("close", () => {
  fs.writeFileSync(out, JSON.stringify({ topics: byTopic, statusErrors }));
  process.exit(0);
});
