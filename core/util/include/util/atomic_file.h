// util/atomic_file.h — files that appear whole or not at all: the one owner of the
// temporary-file-and-rename pattern every writer of the project goes through (images,
// glTF sets, tangent maps, stroke files, the demo scene).
//
// A file is written to a hidden temporary beside its target, ".<stem>.tmp-<pid>-<n><ext>"
// (same directory, so the rename never crosses a file system; same extension, so writers
// that pick a format from the name still can), and renamed over the target only when it
// is complete:
//  - one file: write_atomically(path, write) calls write(tmp) and commits, or removes the
//    temporary and rethrows; write_file_atomically(path, bytes) for bytes in memory.
//  - several files as one transaction: AtomicFileSet. Each file is written to its own
//    temporary; commit() first moves existing targets aside, then renames every
//    temporary; on any failure the new files are removed and the old ones put back, so
//    the targets are either all new or all as they were. Temporaries never committed are
//    removed by the destructor.
// Failures throw microsculpt::Error naming the target (never the temporary).
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace microsculpt {

/// A fresh temporary path beside `path` (see above). Throws Error when `path` has no file
/// name or its directory does not exist or is not a directory.
std::string make_temp_path(const std::string &path);
/// Renames `tmp_path` over `path`; on failure removes `tmp_path` and throws Error naming
/// `path`.
void commit_temp_file(const std::string &tmp_path, const std::string &path);
/// Removes a temporary file; a missing file is not an error.
void discard_temp_file(const std::string &tmp_path);
/// Fails (Error naming `path`) unless `path` could be written: a file name in a directory
/// that exists. Nothing is created.
void check_output_directory(const std::string &path);

/// Writes `size` bytes to `path` directly (truncating it): the filling of a temporary.
/// Throws Error naming `path`.
void write_file_bytes(const std::string &path, const void *data, size_t size);

/// Calls `write(tmp_path)` and renames tmp_path to `path` on success; removes the
/// temporary file and rethrows on failure. tmp_path keeps the extension of path.
template <typename F>
void write_atomically(const std::string &path, F &&write) {
    std::string tmp = make_temp_path(path);
    try {
        write(tmp);
    } catch (...) {
        discard_temp_file(tmp);
        throw;
    }
    commit_temp_file(tmp, path);
}

/// `bytes` as the whole content of `path`, atomically.
void write_file_atomically(const std::string &path, const void *data, size_t size);
inline void write_file_atomically(const std::string &path, const std::string &bytes) {
    write_file_atomically(path, bytes.data(), bytes.size());
}

/// Several files committed as one transaction (see above).
class AtomicFileSet {
  public:
    AtomicFileSet() = default;
    AtomicFileSet(const AtomicFileSet &) = delete;
    AtomicFileSet &operator=(const AtomicFileSet &) = delete;
    /// Removes every temporary not committed.
    ~AtomicFileSet();

    /// A temporary path for `target`, to be filled by the caller and renamed by commit().
    std::string add(const std::string &target);
    /// A temporary for `target` holding `size` bytes.
    void add_bytes(const std::string &target, const void *data, size_t size);
    /// Takes over a temporary someone else wrote for `target`: committed or removed with
    /// the set's own files.
    void adopt(const std::string &target, const std::string &tmp_path);
    /// (target, temporary) of every file not committed yet, in the order they were added.
    const std::vector<std::pair<std::string, std::string>> &files() const { return m_files; }
    /// Hands the temporaries over to the caller (who then commits or discards them): the
    /// set forgets them.
    std::vector<std::pair<std::string, std::string>> release();

    /// All or nothing: a target that is a directory is refused before anything moves;
    /// existing targets are moved aside, every temporary is renamed over its target, and
    /// on any failure the new files are removed and the old ones restored (Error naming
    /// the target that failed). Afterwards the set is empty.
    void commit();

  private:
    std::vector<std::pair<std::string, std::string>> m_files;  ///< (target, temporary)
};

}  // namespace microsculpt
