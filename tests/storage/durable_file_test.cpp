// write_file_durably and remove_abandoned_temporaries: small files that a crash never tears.

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include "semvtr/storage/durable_file.hpp"
#include "semvtr/storage/store_error.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using semvtr::test::ended_pid;
using semvtr::test::hidden;
using semvtr::test::TempDir;
using semvtr::test::write_text;
namespace fs = std::filesystem;

namespace {

unsigned permissions(const fs::path& path) {
  struct stat st {};
  REQUIRE(::stat(path.c_str(), &st) == 0);
  return st.st_mode & 0777;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST_CASE("a durable write replaces the contents and leaves no temporary", "[storage][durable]") {
  TempDir dir;
  write_text(dir.path() / "settings.json", "old");
  write_file_durably(dir.path() / "settings.json", "new");
  CHECK(read_text(dir.path() / "settings.json") == "new");
  CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 1);
}

TEST_CASE("a durable write with mode 0600 gives a file only its owner reads", "[storage][durable]") {
  TempDir dir;
  write_file_durably(dir.path() / "secret", "s3cret", 0600);
  CHECK(permissions(dir.path() / "secret") == 0600);
}

TEST_CASE("a durable write into a missing folder is an io error naming the file", "[storage][durable]") {
  TempDir dir;
  try {
    write_file_durably(dir.path() / "no-such-folder" / "f", "x");
    FAIL("no error");
  } catch (const StoreError& e) {
    CHECK(e.kind == StoreError::Kind::io);
    CHECK_THAT(e.what(), Catch::Contains("no-such-folder"));
  }
}

TEST_CASE("temporaries of ended processes are removed, those of live ones kept", "[storage][durable]") {
  TempDir dir;
  const fs::path dead = dir.path() / hidden("tokens.json", ended_pid());
  const fs::path live = dir.path() / hidden("tokens.json", static_cast<long>(::getppid()));
  write_text(dead, "{\"operator\": \"to");
  write_text(live, "{");
  write_text(dir.path() / "tokens.json", "{}");
  const std::vector<fs::path> removed = remove_abandoned_temporaries(dir.path());
  CHECK(removed == std::vector<fs::path>{dead});
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(live));
  CHECK(fs::exists(dir.path() / "tokens.json"));
}
