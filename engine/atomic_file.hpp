#pragma once
// Crash-safe file output: a file written through these functions is either complete or absent.
//
// The bytes go to a temporary file in the destination's directory (same filesystem, so the final
// rename is atomic), which is flushed and fsync'ed before it is renamed over the destination.
// A reader, or a run restarted after a crash or a full disk, therefore never sees a truncated
// snapshot, and a file already at the destination keeps its old bytes when writing fails.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace ibsph {

// Writes whatever `fill` puts into the stream to `path`, atomically. Throws std::runtime_error
// naming the path and the system's error text if the temporary cannot be created, written,
// synced or renamed, or if `fill` leaves the stream failed; an exception thrown by `fill` itself
// propagates unchanged. In every failure case the temporary is removed.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& fill);

// Same, for bytes already in memory.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace ibsph
