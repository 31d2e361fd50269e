// Whole-file reads and crash-safe writes.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace zenith {

// The most a configuration, map, calibration, launch or key file may hold: far above any
// real one (a 2,000-landmark map is about 200 kB), far below what hurts a robot.
inline constexpr std::size_t kMaxReadFileBytes = 64u << 20;

// Reads a whole regular file of at most `max_bytes`. Throws InputError naming the path when
// it cannot be read, is not a regular file (a device such as /dev/zero, a pipe, a folder)
// or is larger.
std::string ReadFile(const std::string& path, std::size_t max_bytes = kMaxReadFileBytes);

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
