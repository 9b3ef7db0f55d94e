// tests/core/test_atomic_file.cpp — util/atomic_file.h: single atomic writes (the temporary
// is hidden, beside the target, keeps its extension, and is gone after a failure) and the
// all-or-nothing commit of a set of files (existing targets replaced together, restored
// when any rename fails, temporaries removed when the set is dropped). Files are read back
// with plain streams.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "stats/test_support.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace microsculpt {
namespace {

namespace fs = std::filesystem;

std::string content_of(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void put(const std::string &path, const std::string &bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

std::set<std::string> entries(const fs::path &dir) {
    std::set<std::string> names;
    for (const auto &e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

/// The Error message f throws ("" and a failure when it throws none).
template <typename F>
std::string error_of(F &&f) {
    try {
        f();
    } catch (const Error &e) {
        return e.what();
    }
    ADD_FAILURE() << "no Error thrown";
    return "";
}

void expect_one_line_naming(const std::string &msg, const std::string &path) {
    EXPECT_EQ(msg.compare(0, path.size() + 2, path + ": "), 0) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(AtomicFile, WriteAtomicallyDiscardsOnFailure) {
    test::TempDir dir("atomic");
    const std::string target = dir.file("out.exr");
    std::string seen_tmp;
    EXPECT_THROW(write_atomically(target,
                                  [&](const std::string &tmp) {
                                      seen_tmp = tmp;
                                      put(tmp, "half a file");
                                      ASSERT_TRUE(fs::exists(tmp));
                                      throw Error(target + ": simulated failure");
                                  }),
                 Error);
    EXPECT_TRUE(entries(dir.path()).empty());
    // The temporary file is hidden, beside the target, and keeps its extension.
    const fs::path tmp(seen_tmp);
    EXPECT_EQ(tmp.parent_path(), dir.path());
    EXPECT_EQ(tmp.filename().string()[0], '.');
    EXPECT_EQ(tmp.extension(), ".exr");
    EXPECT_NE(make_temp_path(target), make_temp_path(target));

    // Success: only the target remains and it holds what was written.
    write_atomically(target, [&](const std::string &t) { put(t, "whole"); });
    EXPECT_EQ(entries(dir.path()), std::set<std::string>{"out.exr"});
    EXPECT_EQ(content_of(target), "whole");

    // A failing commit removes the temporary file; discarding a missing file is silent.
    const std::string tmp2 = make_temp_path(dir.file("x.png"));
    put(tmp2, "data");
    fs::create_directory(dir.file("x.png"));
    expect_one_line_naming(error_of([&] { commit_temp_file(tmp2, dir.file("x.png")); }),
                           dir.file("x.png"));
    EXPECT_FALSE(fs::exists(tmp2));
    discard_temp_file(dir.file("never_existed.png"));
}

TEST(AtomicFile, BytesAndDirectoryChecks) {
    test::TempDir dir("atomic");
    write_file_atomically(dir.file("a.bin"), std::string("\0\1\2", 3));
    EXPECT_EQ(content_of(dir.file("a.bin")), std::string("\0\1\2", 3));
    write_file_atomically(dir.file("a.bin"), "again");
    EXPECT_EQ(content_of(dir.file("a.bin")), "again");
    EXPECT_EQ(entries(dir.path()), std::set<std::string>{"a.bin"});

    const std::string nodir = dir.file("nope/x.txt");
    std::string msg = error_of([&] { check_output_directory(nodir); });
    expect_one_line_naming(msg, nodir);
    EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
    expect_one_line_naming(error_of([&] { write_file_atomically(nodir, "x"); }), nodir);
    const std::string under_file = dir.file("a.bin/x.txt");
    msg = error_of([&] { make_temp_path(under_file); });
    EXPECT_NE(msg.find("is not a directory"), std::string::npos) << msg;
    EXPECT_NO_THROW(check_output_directory(dir.file("fresh.txt")));
    EXPECT_NO_THROW(check_output_directory("relative_name_in_cwd.txt"));
    EXPECT_FALSE(fs::exists(dir.file("fresh.txt")));
    EXPECT_EQ(entries(dir.path()), std::set<std::string>{"a.bin"});
}

TEST(AtomicFile, SetCommitsEveryFileTogether) {
    test::TempDir dir("atomic");
    put(dir.file("scene.gltf"), "old gltf");
    put(dir.file("scene.bin"), "old bin");
    AtomicFileSet files;
    files.add_bytes(dir.file("scene.bin"), "new bin", 7);
    put(files.add(dir.file("scene.gltf")), "new gltf");
    files.add_bytes(dir.file("tex.png"), "png", 3);
    ASSERT_EQ(files.files().size(), 3u);
    // Nothing is visible before the commit (the temporaries are hidden).
    EXPECT_EQ(content_of(dir.file("scene.gltf")), "old gltf");
    EXPECT_FALSE(fs::exists(dir.file("tex.png")));
    files.commit();
    EXPECT_TRUE(files.files().empty());
    EXPECT_EQ(content_of(dir.file("scene.gltf")), "new gltf");
    EXPECT_EQ(content_of(dir.file("scene.bin")), "new bin");
    EXPECT_EQ(content_of(dir.file("tex.png")), "png");
    EXPECT_EQ(entries(dir.path()), (std::set<std::string>{"scene.gltf", "scene.bin", "tex.png"}));
}

TEST(AtomicFile, SetRestoresTheOldFilesWhenARenameFails) {
    test::TempDir dir("atomic");
    put(dir.file("a.txt"), "old a");
    put(dir.file("b.txt"), "old b");
    {
        AtomicFileSet files;
        files.add_bytes(dir.file("a.txt"), "new a", 5);
        files.add_bytes(dir.file("b.txt"), "new b", 5);
        // c's temporary disappears before the commit: its rename fails after a and b moved.
        std::string c = files.add(dir.file("c.txt"));
        EXPECT_FALSE(fs::exists(c));
        expect_one_line_naming(error_of([&] { files.commit(); }), dir.file("c.txt"));
    }
    EXPECT_EQ(content_of(dir.file("a.txt")), "old a");
    EXPECT_EQ(content_of(dir.file("b.txt")), "old b");
    EXPECT_EQ(entries(dir.path()), (std::set<std::string>{"a.txt", "b.txt"}));

    // A target that is a directory is refused before anything moves.
    fs::create_directory(dir.file("d.txt"));
    {
        AtomicFileSet files;
        files.add_bytes(dir.file("a.txt"), "new a", 5);
        files.add_bytes(dir.file("d.txt"), "new d", 5);
        std::string msg = error_of([&] { files.commit(); });
        expect_one_line_naming(msg, dir.file("d.txt"));
        EXPECT_NE(msg.find("is a directory"), std::string::npos) << msg;
    }
    EXPECT_EQ(content_of(dir.file("a.txt")), "old a");
    EXPECT_EQ(entries(dir.path()), (std::set<std::string>{"a.txt", "b.txt", "d.txt"}));
}

TEST(AtomicFile, DroppedSetRemovesItsTemporariesAndAdoptsOthers) {
    test::TempDir dir("atomic");
    std::string foreign = make_temp_path(dir.file("map.png"));
    put(foreign, "map");
    {
        AtomicFileSet files;
        files.add_bytes(dir.file("x.gltf"), "x", 1);
        files.adopt(dir.file("map.png"), foreign);
        EXPECT_EQ(entries(dir.path()).size(), 2u);  // two hidden temporaries
    }
    EXPECT_TRUE(entries(dir.path()).empty());

    // Adopted temporaries commit with the set's own; released ones are the caller's.
    foreign = make_temp_path(dir.file("map.png"));
    put(foreign, "map");
    std::vector<std::pair<std::string, std::string>> handed;
    {
        AtomicFileSet files;
        files.adopt(dir.file("map.png"), foreign);
        files.add_bytes(dir.file("x.gltf"), "x", 1);
        files.commit();
        files.add_bytes(dir.file("later.gltf"), "l", 1);
        handed = files.release();
        EXPECT_TRUE(files.files().empty());
    }
    EXPECT_EQ(content_of(dir.file("map.png")), "map");
    EXPECT_EQ(content_of(dir.file("x.gltf")), "x");
    ASSERT_EQ(handed.size(), 1u);
    EXPECT_EQ(handed[0].first, dir.file("later.gltf"));
    EXPECT_EQ(content_of(handed[0].second), "l");  // not removed by the set
    commit_temp_file(handed[0].second, handed[0].first);
    EXPECT_EQ(entries(dir.path()), (std::set<std::string>{"map.png", "x.gltf", "later.gltf"}));
}

}  // namespace
}  // namespace microsculpt
