// Reads a coplan MCAP recording with @mcap/core (its indexed reader; zstd and lz4 from
// @mcap/support) and decodes the mission's CDR messages with @foxglove/omgidl-parser and
// -serialization from the IDL the file carries (none of them code of coplan):
// node recording.cjs FILE.mcap OUT.json
// Writes every channel's message count, and every Measurement decoded.
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

async function main() {
  const [file, out] = process.argv.slice(2);
  const fd = await fs.promises.open(file, "r");
  const readable = {
    size: async () => BigInt((await fd.stat()).size),
    read: async (offset, size) => {
      const buf = Buffer.alloc(Number(size));
      await fd.read(buf, 0, Number(size), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
  const channels = {};
  const readers = {};
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    channels[ch.topic] = { count: 0, messageEncoding: ch.messageEncoding, schemaName: schema.name, schemaEncoding: schema.encoding };
    if (schema.encoding === "omgidl")
      readers[id] = new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data)));
  }
  const measurements = [];
  const fieldMaps = [];
  const statuses = [];
  for await (const m of reader.readMessages()) {
    const ch = reader.channelsById.get(m.channelId);
    channels[ch.topic].count += 1;
    if (ch.topic === "/coplan/Measurement") measurements.push(readers[m.channelId].readMessage(m.data));
    if (ch.topic === "/coplan/AgentStatus") {
      const s = readers[m.channelId].readMessage(m.data);
      statuses.push([s.agent_id, s.step, s.health]);
    }
    if (ch.topic === "/coplan/FieldMap") {
      const f = readers[m.channelId].readMessage(m.data);
      fieldMaps.push({ map_id: f.map_id, step: f.step, nx: f.nx, ny: f.ny, n: f.values.length });
    }
  }
  await fd.close();
  fs.writeFileSync(out, JSON.stringify({ channels, measurements, fieldMaps, statuses }, (k, v) => (typeof v === "bigint" ? Number(v) : v)));
}
main().catch((e) => { console.error(`recording.cjs: ${e.stack || e}`); process.exit(1); });
