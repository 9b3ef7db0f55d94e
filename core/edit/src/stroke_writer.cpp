// core/edit/src/stroke_writer.cpp — the `microsculpt_strokes` v1 writer: a StrokeFile as the
// text people read (one line per stroke), from the JSON each camera and stroke was read
// from, and its atomic write (edit/stroke.h).
#include <fstream>

#include <nlohmann/json.hpp>

#include "edit/stroke.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

std::string format_strokes(const StrokeFile &file) {
    std::string out = "{\n  \"microsculpt_strokes\": 1,\n  \"views\": [";
    for (size_t v = 0; v < file.views.size(); ++v) {
        const StrokeView &view = file.views[v];
        const std::string where =
            view.where.empty() ? "views[" + std::to_string(v) + "]" : view.where;
        if (view.camera_source.empty())
            throw Error(where + ": the view's camera has no JSON source to write");
        out += v ? ",\n    {" : "\n    {";
        out += "\"name\": " + nlohmann::json(view.name).dump() +
               ", \"camera\": " + view.camera_source +
               ", \"width\": " + std::to_string(view.width) +
               ", \"height\": " + std::to_string(view.height) + ",\n     \"strokes\": [";
        for (size_t i = 0; i < view.strokes.size(); ++i) {
            const Stroke &s = view.strokes[i];
            if (s.source.empty())
                throw Error(where + ".strokes[" + std::to_string(i) +
                            "]: the stroke has no JSON source to write");
            out += (i ? ",\n       " : "\n       ") + s.source;
        }
        out += "\n     ]}";
    }
    out += "\n  ]\n}\n";
    return out;
}

void write_stroke_text(const std::string &path, const std::string &text) {
    write_atomically(path, [&](const std::string &tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(path + ": cannot open for writing");
        out << text;
        out.close();
        if (!out) throw Error(path + ": write failed");
    });
}

void write_strokes(const std::string &path, const StrokeFile &file) {
    write_stroke_text(path, format_strokes(file));
}

}  // namespace microsculpt
