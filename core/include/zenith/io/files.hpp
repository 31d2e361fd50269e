// Whole-file reads and crash-safe writes.
#pragma once

#include <string>
#include <string_view>

namespace zenith {

// Reads a whole file. Throws InputError naming the path when it cannot be read.
std::string ReadFile(const std::string& path);

// Replaces `path` with `contents` atomically: the data goes to a temporary file in the
// same folder, is flushed to disk, then renamed over `path`, and the folder is synced.
// A crash at any point leaves either the old file or the new one, never a mix.
// Throws InputError naming the path on failure (the old file is then untouched).
// `mode`: the file's permissions from the start (0600 for private keys: never readable by
// others, not even for a moment).
void WriteFileAtomic(const std::string& path, std::string_view contents, unsigned mode = 0644);

// Shortest decimal text that reads back to exactly the same double.
std::string FormatDouble(double value);

}  // namespace zenith
