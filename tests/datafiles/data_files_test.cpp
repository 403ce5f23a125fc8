// Where the shipped files are found: each place of the search order in a temporary tree, which
// one wins when two hold the file, and the error that lists every place tried.

#include <unistd.h>

#include <fstream>

#include <catch2/catch.hpp>

#include "semvtr/datafiles/data_files.hpp"

namespace fs = std::filesystem;
using semvtr::data_places;
using semvtr::DataEnvironment;
using semvtr::DataFileNotFound;
using semvtr::find_data_file;

namespace {

const fs::path kModel = fs::path("models") / "net.onnx";

// A temporary folder standing for a whole machine: prefixes, a home, a checkout.
struct Tree {
  fs::path root = fs::temp_directory_path() / ("semvtr-data-files-test-" + std::to_string(getpid()));
  Tree() {
    fs::remove_all(root);
    fs::create_directories(root);
  }
  ~Tree() { fs::remove_all(root); }
  // Creates root/dir/models/net.onnx and returns root/dir.
  fs::path with_model(const fs::path& dir) const {
    fs::create_directories(root / dir / "models");
    std::ofstream(root / dir / kModel) << "net";
    return root / dir;
  }
  // Everything set, nothing holding the model yet: an installed binary in root/opt/bin.
  DataEnvironment environment() const {
    DataEnvironment env;
    env.executable = root / "opt" / "bin" / "semvtr";
    env.build_dir = root / "checkout" / "build";
    env.source_dir = root / "checkout";
    env.install_data_dir = root / "usr" / "share" / "semvtr";
    env.home = root / "home";
    env.current_dir = root / "work";
    return env;
  }
};

fs::path found(const DataEnvironment& env) { return find_data_file(kModel, data_places(env), "model", ""); }

}  // namespace

TEST_CASE("$SEMVTR_DATA_DIR is searched before every other place") {
  Tree t;
  DataEnvironment env = t.environment();
  env.data_dir_variable = t.with_model("mine");
  t.with_model("opt/bin");
  CHECK(found(env) == t.root / "mine" / kModel);
}

TEST_CASE("a folder unpacked as is finds the file next to the executable") {
  Tree t;
  t.with_model("opt/bin");
  t.with_model("usr/share/semvtr");
  CHECK(found(t.environment()) == t.root / "opt" / "bin" / kModel);
}

TEST_CASE("an installed tree moved to another prefix finds its share/semvtr") {
  Tree t;
  t.with_model("opt/share/semvtr");
  t.with_model("usr/share/semvtr");  // the prefix compiled in comes later
  CHECK(found(t.environment()) == t.root / "opt" / "share" / "semvtr" / kModel);
}

TEST_CASE("the prefix compiled in is searched when the executable's own tree has no file") {
  Tree t;
  t.with_model("usr/share/semvtr");
  CHECK(found(t.environment()) == t.root / "usr" / "share" / "semvtr" / kModel);
}

TEST_CASE("an executable in its build tree reads the checkout before the installed copy") {
  Tree t;
  t.with_model("checkout");
  t.with_model("usr/share/semvtr");
  DataEnvironment env = t.environment();
  env.executable = t.root / "checkout" / "build" / "app" / "semvtr";
  CHECK(found(env) == t.root / "checkout" / kModel);
}

TEST_CASE("an executable outside its build tree never reads the checkout") {
  Tree t;
  t.with_model("checkout");
  CHECK_THROWS_AS(found(t.environment()), DataFileNotFound);
}

TEST_CASE("the user data dir is $XDG_DATA_HOME/semvtr when set") {
  Tree t;
  DataEnvironment env = t.environment();
  env.xdg_data_home = t.root / "xdg";
  t.with_model("xdg/semvtr");
  t.with_model("home/.local/share/semvtr");
  CHECK(found(env) == t.root / "xdg" / "semvtr" / kModel);
}

TEST_CASE("the user data dir is ~/.local/share/semvtr without $XDG_DATA_HOME") {
  Tree t;
  t.with_model("home/.local/share/semvtr");
  t.with_model("work");
  CHECK(found(t.environment()) == t.root / "home" / ".local" / "share" / "semvtr" / kModel);
}

TEST_CASE("the current directory is the last place") {
  Tree t;
  t.with_model("work");
  CHECK(found(t.environment()) == t.root / "work" / kModel);
}

TEST_CASE("a place reached twice is listed once") {
  Tree t;
  DataEnvironment env = t.environment();
  env.current_dir = t.root / "opt" / "bin" / ".";
  CHECK(data_places(env).size() == 4);  // bin, share/semvtr, prefix, user dir; bin again dropped
  CHECK(data_places(env).back().dir == t.root / "home" / ".local" / "share" / "semvtr");
}

TEST_CASE("the error names the file, every path tried with its reason, and the remedy") {
  Tree t;
  DataEnvironment env = t.environment();
  env.data_dir_variable = t.root / "mine";
  const std::string bin = (t.root / "opt" / "bin" / kModel).string();
  const std::string share = (t.root / "opt" / "share" / "semvtr" / kModel).string();
  const std::string work = (t.root / "work" / kModel).string();
  CHECK_THROWS_WITH(find_data_file(kModel, data_places(env), "detector model", "run setup-models.sh"),
                    "detector model 'models/net.onnx' not found; looked in:\n  " + (t.root / "mine" / kModel).string() +
                        " ($SEMVTR_DATA_DIR)\n  " + bin + " (next to the executable)\n  " + share +
                        " (the executable's ../share/semvtr)\n  " +
                        (t.root / "usr" / "share" / "semvtr" / kModel).string() + " (the install prefix)\n  " +
                        (t.root / "home" / ".local" / "share" / "semvtr" / kModel).string() +
                        " (the user data dir)\n  " + work + " (the current directory)\nrun setup-models.sh");
}
