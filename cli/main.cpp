// cli/main.cpp — `microsculpt`: dispatch to the subcommands and map errors to exit codes.
#include <cstdio>

#include "commands.h"
#include "util/error.h"

int main(int argc, char **argv) {
    using namespace microsculpt;
    CLI::App app{"microsculpt — draw the anisotropic highlights you want"};
    app.set_version_flag("--version", std::string("microsculpt ") + MICROSCULPT_VERSION);
    app.require_subcommand(1);
    std::function<int()> run;
    cli::register_render(app, &run);
    cli::register_info(app, &run);
    cli::register_demo(app, &run);
    cli::register_bench(app, &run);
    cli::register_bake(app, &run);
    cli::register_sculpt(app, &run);
    cli::register_serve(app, &run);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp &e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp &e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion &e) {
        return app.exit(e);
    } catch (const CLI::ParseError &e) {
        app.exit(e);
        return 2;
    }
    try {
        return run ? run() : 2;
    } catch (const Error &e) {
        std::fprintf(stderr, "microsculpt: %s\n", e.what());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "microsculpt: %s\n", e.what());
        return 1;
    }
}
