#pragma once
/// Files that are either wholly the old or wholly the new content, even across a crash: written to a
/// temporary file in the same folder, fsynced, closed, renamed over the target, and the folder fsynced;
/// every step's error is checked. Optionally the old content is kept beside it (renamed to
/// `previous_path` first), so a reader that finds the new file damaged can fall back to the one before.

#include <string>

namespace daisy::runtime {

/// Writes `text` to `path` atomically. With `previous_path`, an existing `path` is renamed to it first
/// (after the new content is durable in the temporary file): a crash between the two renames leaves
/// `previous_path` and no `path`. Returns an empty string on success, else what failed (with the path
/// and errno's text); the temporary file is removed on failure.
std::string writeFileAtomically(const std::string& path, const std::string& text, const std::string& previous_path = {});

}  // namespace daisy::runtime
