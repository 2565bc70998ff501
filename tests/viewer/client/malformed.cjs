// A client that sends coplan-foxglove N malformed messages (not JSON, wrong ops and fields,
// binary frames), as fast as its socket takes them, and counts the error statuses it gets back:
// node malformed.cjs URL N OUT.json
"use strict";
const fs = require("fs");
const WebSocket = require("ws");

const [url, n, out] = process.argv.slice(2);
const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
const bad = [
  "not json", "{", "[]", "42", "{}", '{"op": 7}', '{"op": "subscribe"}', '{"op": "subscribe", "subscriptions": 3}',
  '{"op": "subscribe", "subscriptions": [{"id": -1, "channelId": 0}]}',
  '{"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 999999}]}',
  '{"op": "unsubscribe", "subscriptionIds": ["x"]}', '{"op": "advertise", "channels": []}', '{"op": "setParameters"}',
  '{"op": "' + "x".repeat(5000) + '"}', "\u0000\u0001garbage",
  '{"op": "a' + "\u00e9".repeat(100) + '"}',  // the op's name, cut at 64 bytes, ends inside a character
];
let errors = 0, sent = 0;
ws.on("message", (data, isBinary) => {
  if (isBinary) return;
  const m = JSON.parse(data.toString());
  if (m.op === "status" && m.level === 2) errors += 1;
});
ws.on("open", () => {
  for (let i = 0; i < Number(n); ++i) {
    if (i % 7 === 3) ws.send(Buffer.from([2, 0, 0, 0, i & 255]));  // binary: no services here
    else ws.send(bad[i % bad.length]);
    sent += 1;
  }
});
ws.on("close", () => { fs.writeFileSync(out, JSON.stringify({ sent, errors })); process.exit(0); });
ws.on("error", (e) => { console.error(`malformed.cjs: ${e}`); });
