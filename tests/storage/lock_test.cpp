// Locks: manifest updates serialised per route, one process per data directory.

#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "semvtr/storage/data_dir_lock.hpp"
#include "semvtr/storage/route_store.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using semvtr::test::grid_keyframe;
using semvtr::test::TempDir;

namespace {

constexpr int kKeyframes = 3;
constexpr int kRoutes = 8;

std::unique_ptr<RouteWriter> taught(RouteStore& store, const std::string& id) {
  auto writer = store.create(id, "first", {640, 480}, nlohmann::json::object());
  for (int i = 0; i < kKeyframes; ++i) writer->append(grid_keyframe(i, 2));
  return writer;
}

// Renames `id` until `stop`, then once more to "final".
void rename_until(RouteStore& store, const std::string& id, const std::atomic<bool>& stop, std::atomic<int>& done) {
  for (int i = 0; !stop; ++i) {
    store.rename(id, "name-" + std::to_string(i));
    ++done;
  }
  store.rename(id, "final");
}

void check_survived(const RouteStore& store, const std::string& id) {
  const RouteManifest m = store.manifest(id);
  INFO("route " << id);
  CHECK(m.name == "final");
  CHECK(m.keyframe_count == kKeyframes);
  CHECK(m.complete);
}

// A forked child, killed (SIGKILL) and reaped when this goes out of scope, even on a failure.
struct Child {
  pid_t pid;
  ~Child() {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
};

StoreError lock_error(const std::filesystem::path& dir) {
  try {
    DataDirLock second(dir);
  } catch (const StoreError& e) {
    return e;
  }
  FAIL("the second lock was taken");
  return StoreError(StoreError::Kind::io, "");
}

std::string in_use_message(const std::filesystem::path& dir, long pid) {
  return dir.string() + " is in use by another semvtr process (pid " + std::to_string(pid) +
         "); stop it or use --data OTHER";
}

}  // namespace

TEST_CASE("renames on two threads during a finish keep both the last name and the keyframe count", "[storage][lock]") {
  TempDir dir;
  RouteStore store(dir.path());
  for (int r = 0; r < kRoutes; ++r) {
    const std::string id = "r" + std::to_string(r);
    auto writer = taught(store, id);
    std::atomic<bool> stop{false};
    std::atomic<int> done{0};
    std::thread a([&] { rename_until(store, id, stop, done); });
    std::thread b([&] { rename_until(store, id, stop, done); });
    while (done < 4) std::this_thread::yield();
    writer->finish();
    stop = true;
    a.join();
    b.join();
    check_survived(store, id);
  }
}

TEST_CASE("renames in another process during a finish keep both the last name and the keyframe count",
          "[storage][lock]") {
  TempDir dir;
  RouteStore store(dir.path());
  for (int r = 0; r < kRoutes; ++r) {
    const std::string id = "r" + std::to_string(r);
    auto writer = taught(store, id);
    int ready[2];
    REQUIRE(::pipe(ready) == 0);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {  // renames until killed; tells the parent after the first few
      try {
        RouteStore other(dir.path());
        for (int i = 0;; ++i) {
          other.rename(id, "name-" + std::to_string(i));
          if (i == 3 && ::write(ready[1], "x", 1) != 1) ::_exit(1);
        }
      } catch (const std::exception&) {
        ::_exit(2);  // the parent's read fails and says so
      }
    }
    ::close(ready[1]);  // so a child that dies early ends the read
    {
      const Child renamer{child};  // killed at the end: a rename cut short leaves the manifest whole
      char x;
      REQUIRE(::read(ready[0], &x, 1) == 1);
      writer->finish();
    }
    ::close(ready[0]);
    store.rename(id, "final");
    check_survived(store, id);
  }
}

TEST_CASE("a second lock on a data directory fails naming the holder's pid", "[storage][lock]") {
  TempDir dir;
  DataDirLock first(dir.path() / "data");
  const StoreError e = lock_error(dir.path() / "data");
  CHECK(e.kind == StoreError::Kind::in_use);
  CHECK(std::string(e.what()) == in_use_message(dir.path() / "data", ::getpid()));
}

TEST_CASE("a released data directory can be locked again", "[storage][lock]") {
  TempDir dir;
  { DataDirLock first(dir.path()); }
  DataDirLock again(dir.path());
  CHECK(std::filesystem::exists(again.path()));
}

TEST_CASE("a data directory locked by a process that is killed can be locked at once", "[storage][lock]") {
  TempDir dir;
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    try {
      DataDirLock held(dir.path());
      if (::write(ready[1], "x", 1) != 1) ::_exit(1);
      ::pause();
    } catch (const std::exception&) {
      ::_exit(2);  // the parent's read fails and says so
    }
    ::_exit(0);
  }
  ::close(ready[1]);
  {
    const Child holder{child};
    char x;
    REQUIRE(::read(ready[0], &x, 1) == 1);
    CHECK(std::string(lock_error(dir.path()).what()) == in_use_message(dir.path(), child));
  }
  ::close(ready[0]);
  CHECK_NOTHROW(DataDirLock(dir.path()));
}
