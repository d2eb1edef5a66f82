// Opens a recording with @mcap/core's McapIndexedReader (the reader Foxglove uses for
// local files), zstd chunks decompressed by @foxglove/wasm-zstd: what both scripts here
// start from. Returns the reader and the open file (close it when done).
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import zstd from "@foxglove/wasm-zstd";

export async function openIndexed(path) {
  await zstd.isLoaded;
  const file = await open(path, "r");
  const readable = {
    size: async () => BigInt((await file.stat()).size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      const { bytesRead } = await file.read(buffer, 0, buffer.length, Number(offset));
      if (bytesRead !== buffer.length) {
        throw new Error(`short read at ${offset}: ${bytesRead} of ${length}`);
      }
      return buffer;
    },
  };
  try {
    const reader = await McapIndexedReader.Initialize({
      readable,
      decompressHandlers: {
        zstd: (data, size) => zstd.decompress(data, Number(size)),
      },
    });
    return { reader, file };
  } catch (e) {
    await file.close();
    throw e;
  }
}
