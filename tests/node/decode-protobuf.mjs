// Decodes every protobuf message of a recording the way Foxglove does: the schema record's
// FileDescriptorSet through protobufjs (`Root.fromDescriptor`, then `lookupType` of the
// schema's name), each message with `decode` and `toObject`. Prints one JSON object:
//   {"messages": [{"topic", "schema", "log_time", "object"}...]}
// with 64-bit integers and enums as strings, and the doubles JSON cannot hold (-0, NaN,
// the infinities) as the strings "-0", "NaN", "Infinity", "-Infinity".
// Exits non-zero with the reason when a schema or a message does not decode.
// Usage: node decode-protobuf.mjs FILE.mcap
import { openIndexed } from "./open-indexed.mjs";
import protobufjs from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";

const path = process.argv[2];
if (!path) {
  console.error("usage: node decode-protobuf.mjs FILE.mcap");
  process.exit(2);
}
const special = (_key, value) => {
  if (typeof value !== "number") return value;
  if (Object.is(value, -0)) return "-0";
  if (!Number.isFinite(value)) return String(value);
  return value;
};
let file;
try {
  const opened = await openIndexed(path);
  file = opened.file;
  const reader = opened.reader;
  const types = new Map();
  for (const [id, channel] of reader.channelsById) {
    if (channel.messageEncoding !== "protobuf") continue;
    const schema = reader.schemasById.get(channel.schemaId);
    if (!schema || schema.encoding !== "protobuf") {
      throw new Error(`${channel.topic}: protobuf messages without a protobuf schema`);
    }
    const set = descriptor.FileDescriptorSet.decode(schema.data);
    const root = protobufjs.Root.fromDescriptor(set);
    root.resolveAll();
    types.set(id, { topic: channel.topic, schema: schema.name, type: root.lookupType(schema.name) });
  }
  const messages = [];
  for await (const message of reader.readMessages()) {
    const entry = types.get(message.channelId);
    if (!entry) continue;
    const object = entry.type.toObject(entry.type.decode(message.data), {
      longs: String,
      enums: String,
    });
    messages.push({
      topic: entry.topic,
      schema: entry.schema,
      log_time: String(message.logTime),
      object,
    });
  }
  console.log(JSON.stringify({ messages }, special));
} catch (e) {
  console.error(String(e?.stack ?? e));
  process.exit(1);
} finally {
  await file?.close();
}
