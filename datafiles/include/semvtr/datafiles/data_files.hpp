#pragma once
// Where semvtr finds the files it ships with (models/, web/), wherever it runs from: an ordered
// list of places, the first holding the file wins, and when none does the error lists them all.
//
// The order (data_places):
//   1. $SEMVTR_DATA_DIR                      when set: the user's explicit choice
//   2. the executable's directory            a folder unpacked as is
//   3. the executable's ../share/semvtr      an installed tree, wherever its prefix was moved
//   4. the source tree                       only for an executable inside its build tree, so a
//                                            developer's build reads the checkout's web/ and models/
//   5. PREFIX/share/semvtr                   the prefix compiled in (CMAKE_INSTALL_PREFIX)
//   6. $XDG_DATA_HOME/semvtr                 default ~/.local/share/semvtr
//   7. the current directory                 what semvtr did before, for a copied binary
// Paths a user gives (--model FILE, --web DIR) are not searched: they are used as given.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace semvtr {

// One place searched and why it is on the list, e.g. {"/usr/share/semvtr", "the install prefix"}.
struct DataPlace {
  std::filesystem::path dir;
  std::string why;
};

// What the places are derived from; current_data_environment() reads this process's. Empty
// members are left out of the list.
struct DataEnvironment {
  std::filesystem::path data_dir_variable;  // $SEMVTR_DATA_DIR
  std::filesystem::path executable;         // /proc/self/exe
  std::filesystem::path build_dir;          // the build tree compiled in
  std::filesystem::path source_dir;         // the source tree compiled in
  std::filesystem::path install_data_dir;   // PREFIX/share/semvtr compiled in
  std::filesystem::path xdg_data_home;      // $XDG_DATA_HOME
  std::filesystem::path home;               // $HOME
  std::filesystem::path current_dir;
};

DataEnvironment current_data_environment();

// The places in search order (above), duplicates removed.
std::vector<DataPlace> data_places(const DataEnvironment& env);

// No place holds the file; what() lists every path tried, one a line.
class DataFileNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The first place/relative that exists. Throws DataFileNotFound:
//   "<what> 'models/x.onnx' not found; looked in:
//      /opt/semvtr/bin/models/x.onnx (next to the executable)
//      ...
//    <remedy>"
std::filesystem::path find_data_file(const std::filesystem::path& relative, const std::vector<DataPlace>& places,
                                     const std::string& what, const std::string& remedy);

// find_data_file in this process's places.
std::filesystem::path find_data_file(const std::filesystem::path& relative, const std::string& what,
                                     const std::string& remedy);

}  // namespace semvtr
