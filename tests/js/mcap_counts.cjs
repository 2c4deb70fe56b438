// Count the messages of MCAP files with the TypeScript reference library (@mcap/core), as Foxglove does.
// Usage: node mcap_counts.cjs FILE...   (NODE_PATH must reach @mcap/core and @mcap/support)
// Prints one JSON object per file: {"file", "indexed": {topic: n} | null, "indexed_error", "scan": {topic: n},
// "chunks", "statistics", "schemas": {topic: schema name}, "metadata": [...], "attachments": [...]}.
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");

class FileReadable {
  constructor(buf) { this.buf = buf; }
  async size() { return BigInt(this.buf.length); }
  async read(offset, length) {
    const start = Number(offset);
    return new Uint8Array(this.buf.buffer, this.buf.byteOffset + start, Number(length));
  }
}

function bump(counts, topic) { counts[topic] = (counts[topic] || 0) + 1; }

async function countFile(file, decompressHandlers) {
  const buf = fs.readFileSync(file);
  const out = { file, indexed: null, indexed_error: null, scan: {}, scan_error: null, chunks: 0,
                message_indexes: 0, statistics: null, schemas: {}, metadata: [], attachments: [] };
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileReadable(buf), decompressHandlers });
    out.chunks = reader.chunkIndexes.length;
    out.message_indexes = reader.chunkIndexes.reduce((n, c) => n + c.messageIndexOffsets.size, 0);
    out.statistics = reader.statistics ? { message_count: Number(reader.statistics.messageCount),
                                           channel_count: reader.statistics.channelCount,
                                           chunk_count: reader.statistics.chunkCount } : null;
    const indexed = {};
    for await (const m of reader.readMessages()) {
      const ch = reader.channelsById.get(m.channelId);
      bump(indexed, ch.topic);
      const schema = reader.schemasById.get(ch.schemaId);
      out.schemas[ch.topic] = schema ? schema.name : "";
    }
    out.indexed = indexed;
    for await (const m of reader.readMetadata()) out.metadata.push({ name: m.name, metadata: Object.fromEntries(m.metadata) });
    for await (const a of reader.readAttachments()) out.attachments.push(a.name);
  } catch (e) {
    out.indexed_error = String(e && e.message || e);
  }
  try {
    const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
    stream.append(new Uint8Array(buf.buffer, buf.byteOffset, buf.length));
    const channels = new Map();
    for (let rec; (rec = stream.nextRecord()); ) {
      if (rec.type === "Channel") channels.set(rec.id, rec);
      else if (rec.type === "Message") bump(out.scan, channels.get(rec.channelId).topic);
    }
    if (!stream.done()) out.scan_error = "the file ends before its footer";
  } catch (e) {
    out.scan_error = String(e && e.message || e);
  }
  return out;
}

(async () => {
  const decompressHandlers = await loadDecompressHandlers();
  for (const file of process.argv.slice(2)) {
    process.stdout.write(JSON.stringify(await countFile(file, decompressHandlers)) + "\n");
  }
})().catch((e) => { console.error(String(e && e.stack || e)); process.exit(1); });
