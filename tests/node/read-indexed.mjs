// Opens a recording with @mcap/core's McapIndexedReader (the reader Foxglove uses for
// local files) and prints what it read as one JSON object:
//   {"library", "chunks", "channels": {topic: schemaName}, "messages": {topic: count},
//    "metadata": [name...], "attachments": [name...]}
// Exits non-zero with the reader's message when it refuses the file.
// Usage: node read-indexed.mjs FILE.mcap
import { openIndexed } from "./open-indexed.mjs";

const path = process.argv[2];
if (!path) {
  console.error("usage: node read-indexed.mjs FILE.mcap");
  process.exit(2);
}
let file;
try {
  const opened = await openIndexed(path);
  file = opened.file;
  const reader = opened.reader;
  const channels = {};
  for (const [, channel] of reader.channelsById) {
    channels[channel.topic] = reader.schemasById.get(channel.schemaId)?.name ?? "";
  }
  const topics = new Map([...reader.channelsById].map(([id, c]) => [id, c.topic]));
  const messages = {};
  for await (const message of reader.readMessages()) {
    const topic = topics.get(message.channelId);
    messages[topic] = (messages[topic] ?? 0) + 1;
  }
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push(m.name);
  const attachments = [];
  for await (const a of reader.readAttachments()) attachments.push(a.name);
  console.log(
    JSON.stringify({
      library: reader.header.library,
      chunks: reader.chunkIndexes.length,
      channels,
      messages,
      metadata,
      attachments,
    }),
  );
} catch (e) {
  console.error(`@mcap/core: ${e.message}`);
  process.exit(1);
} finally {
  await file?.close();
}
