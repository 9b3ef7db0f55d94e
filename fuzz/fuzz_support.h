// fuzz/fuzz_support.h — what the libFuzzer targets share: a scratch folder in /dev/shm
// (or /tmp) holding the input under a chosen name, beside a few valid side files that
// fuzzed documents can reference (a.bin: 4 KiB of floats, a.png and m.png: small PNGs),
// and a quiet warning sink. Bad input must surface as microsculpt::Error; anything else
// (a crash, a sanitizer report, another exception type escaping) is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/image.h"
#include "util/image_io.h"

namespace microsculpt::fuzz {

class Scratch {
  public:
    Scratch() {
        namespace fs = std::filesystem;
        fs::path base = fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path();
        m_dir = base / ("microsculpt_fuzz_" + std::to_string(::getpid()));
        fs::create_directories(m_dir);
        std::vector<float> floats(1024);
        for (size_t i = 0; i < floats.size(); ++i) floats[i] = float(i % 7) * 0.25f;
        write("a.bin", floats.data(), floats.size() * sizeof(float));
        Image img(4, 4, 3, 0.5f);
        write_ldr(file("a.png"), img);
        Image mask(64, 48, 1, 1.f);
        write_ldr(file("m.png"), mask, {0.f, false, 8});
        set_warning_sink([](const std::string &) {});
    }
    ~Scratch() {
        std::error_code ec;
        std::filesystem::remove_all(m_dir, ec);
    }
    std::string file(const std::string &name) const { return (m_dir / name).string(); }
    std::string dir() const { return m_dir.string(); }
    /// Writes `n` bytes to `name` in the folder; returns the path.
    std::string write(const std::string &name, const void *data, size_t n) const {
        std::string path = file(name);
        std::ofstream(path, std::ios::binary | std::ios::trunc)
            .write(static_cast<const char *>(data), std::streamsize(n));
        return path;
    }

  private:
    std::filesystem::path m_dir;
};

inline Scratch &scratch() {
    static Scratch s;
    return s;
}

}  // namespace microsculpt::fuzz
