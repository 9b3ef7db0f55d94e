// util/image.h — in-memory float images.
//
// Image is a row-major float image with 1–4 channels. Pixel (0,0) is the TOP-LEFT pixel
// (DESIGN §2); pixel centres sit at (x + 0.5, y + 0.5). Values are linear unless a
// function says otherwise. Images hold no colour-space tag: the loader converts to
// linear where the file format says the data is sRGB-encoded (and texture loaders decide
// per use, see texture.h).
#pragma once

#include <string>
#include <vector>

#include "util/math.h"

namespace microsculpt {

class Image {
  public:
    Image() = default;
    Image(int width, int height, int channels, Float fill = 0.f)
        : m_width(width),
          m_height(height),
          m_channels(channels),
          m_data(size_t(width) * size_t(height) * size_t(channels), fill) {}

    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    bool empty() const { return m_data.empty(); }

    Float &at(int x, int y, int c) { return m_data[(size_t(y) * m_width + x) * m_channels + c]; }
    Float at(int x, int y, int c) const {
        return m_data[(size_t(y) * m_width + x) * m_channels + c];
    }
    /// RGB of a pixel (channel 0 replicated for 1- and 2-channel images).
    Color3f rgb(int x, int y) const {
        const Float *p = &m_data[(size_t(y) * m_width + x) * m_channels];
        return m_channels >= 3 ? Color3f(p[0], p[1], p[2]) : Color3f(p[0]);
    }
    void set_rgb(int x, int y, const Color3f &c) {
        Float *p = &m_data[(size_t(y) * m_width + x) * m_channels];
        p[0] = c.x;
        if (m_channels >= 3) {
            p[1] = c.y;
            p[2] = c.z;
        }
    }

    std::vector<Float> &data() { return m_data; }
    const std::vector<Float> &data() const { return m_data; }

  private:
    int m_width = 0, m_height = 0, m_channels = 0;
    std::vector<Float> m_data;
};

/// sRGB transfer function (IEC 61966-2-1), scalar, per channel.
Float srgb_to_linear(Float v);
Float linear_to_srgb(Float v);

}  // namespace microsculpt
