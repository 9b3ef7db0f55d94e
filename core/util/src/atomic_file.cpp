// core/util/src/atomic_file.cpp — temporaries beside their targets, single renames and the
// all-or-nothing commit of a set of files (atomic_file.h).
#include "util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "util/error.h"

namespace microsculpt {

namespace fs = std::filesystem;

void check_output_directory(const std::string &path) {
    const fs::path target(path);
    if (target.filename().empty()) throw Error(path + ": not a file name");
    const fs::path dir = target.parent_path();
    if (dir.empty()) return;
    std::error_code ec;
    fs::file_status st = fs::status(dir, ec);
    if (!fs::exists(st))
        throw Error(path + ": cannot write: directory '" + dir.string() + "' does not exist");
    if (!fs::is_directory(st))
        throw Error(path + ": cannot write: '" + dir.string() + "' is not a directory");
}

std::string make_temp_path(const std::string &path) {
    check_output_directory(path);
    const fs::path target(path);
    static std::atomic<unsigned long> counter{0};
    const std::string name = "." + target.stem().string() + ".tmp-" +
                             std::to_string(long(::getpid())) + "-" +
                             std::to_string(counter.fetch_add(1)) + target.extension().string();
    return (target.parent_path() / name).string();
}

void commit_temp_file(const std::string &tmp_path, const std::string &path) {
    if (std::rename(tmp_path.c_str(), path.c_str()) != 0) {
        const int err = errno;
        discard_temp_file(tmp_path);
        throw Error(path + ": cannot write: " + std::strerror(err));
    }
}

void discard_temp_file(const std::string &tmp_path) {
    std::error_code ec;
    fs::remove(tmp_path, ec);
}

void write_file_bytes(const std::string &path, const void *data, size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot write");
    out.write(static_cast<const char *>(data), std::streamsize(size));
    out.close();
    if (!out) throw Error(path + ": write error");
}

namespace {

/// write_file_bytes into a temporary; the error names the target, not the temporary.
void fill_temporary(const std::string &tmp, const std::string &target, const void *data,
                    size_t size) {
    try {
        write_file_bytes(tmp, data, size);
    } catch (const Error &e) {
        discard_temp_file(tmp);
        std::string msg = e.what();
        if (msg.compare(0, tmp.size(), tmp) == 0) msg.replace(0, tmp.size(), target);
        throw Error(msg);
    }
}

}  // namespace

void write_file_atomically(const std::string &path, const void *data, size_t size) {
    std::string tmp = make_temp_path(path);
    fill_temporary(tmp, path, data, size);
    commit_temp_file(tmp, path);
}

AtomicFileSet::~AtomicFileSet() {
    for (const auto &f : m_files) discard_temp_file(f.second);
}

std::string AtomicFileSet::add(const std::string &target) {
    std::string tmp = make_temp_path(target);
    m_files.emplace_back(target, tmp);
    return tmp;
}

void AtomicFileSet::add_bytes(const std::string &target, const void *data, size_t size) {
    std::string tmp = make_temp_path(target);
    fill_temporary(tmp, target, data, size);
    m_files.emplace_back(target, tmp);
}

void AtomicFileSet::adopt(const std::string &target, const std::string &tmp_path) {
    m_files.emplace_back(target, tmp_path);
}

std::vector<std::pair<std::string, std::string>> AtomicFileSet::release() {
    std::vector<std::pair<std::string, std::string>> out;
    out.swap(m_files);
    return out;
}

void AtomicFileSet::commit() {
    std::error_code ec;
    for (const auto &f : m_files)
        if (fs::is_directory(f.first, ec)) throw Error(f.first + ": cannot write: is a directory");
    std::vector<std::pair<std::string, std::string>> moved;  // (target, backup)
    std::vector<std::string> committed;
    std::string current;
    try {
        for (const auto &f : m_files) {
            current = f.first;
            if (fs::exists(f.first, ec)) {
                std::string backup = make_temp_path(f.first) + ".old";
                fs::rename(f.first, backup);
                moved.emplace_back(f.first, backup);
            }
            fs::rename(f.second, f.first);
            committed.push_back(f.first);
        }
    } catch (const std::exception &e) {
        for (const std::string &c : committed) fs::remove(c, ec);
        for (const auto &m : moved) fs::rename(m.second, m.first, ec);
        throw Error(current + ": cannot write: " + e.what());
    }
    for (const auto &m : moved) fs::remove(m.second, ec);
    m_files.clear();
}

}  // namespace microsculpt
