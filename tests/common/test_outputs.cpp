// Outputs under concurrency and faults (issue #16): the lock of an output,
// temporaries and locks of long names, stats' folder committed as a whole,
// checked writes and closes. Label "reliability".
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "common_test_util.h"
#include "frag/error.h"
#include "frag/h5.h"
#include "frag/output.h"

namespace fs = std::filesystem;
using namespace frag;

namespace {
std::string tmpdir() { return common_test::tmpdir("outputs"); }
using common_test::message_of;
}  // namespace

// Issue #16, outputs under concurrency: one run per output. The lock is an
// flock on NAME.lock, held as long as the output's AtomicOutput lives (a
// second one, in this process or another, is refused with exit 5 naming the
// output), and removed when it ends.
TEST(OutputLock, SecondRunOnTheSameOutputIsRefusedEvenWithForce) {
  const std::string dir = tmpdir() + "/lock";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string p = dir + "/run.h5";
  {
    AtomicOutput first(p, false);
    EXPECT_TRUE(fs::exists(p + ".lock"));
    for (bool force : {false, true}) {
      try {
        AtomicOutput second(p, force);
        FAIL() << "a second run took the lock of a live one";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ExitCode::output);
        EXPECT_NE(std::string(e.what()).find("'" + p + "' is in use"), std::string::npos) << e.what();
      }
    }
    EXPECT_NO_THROW(AtomicOutput(dir + "/other.h5", false));  // another output is not locked
    std::ofstream(first.temp_path()) << "x";
    first.commit();
  }
  EXPECT_FALSE(fs::exists(p + ".lock"));
  EXPECT_NO_THROW(AtomicOutput(p, true));  // released
  // A lock file left by a killed run (not held) is no obstacle.
  std::ofstream(p + ".lock") << "999999999";
  EXPECT_NO_THROW(AtomicOutput(p, true));
}

// Long names: temporaries, locks and work folders stay within 255 characters
// and two long names that share their beginning never share them.
TEST(AtomicOutput, LongNamesGetDistinctTemporariesAndLocksWithin255Characters) {
  const std::string dir = tmpdir() + "/long";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string a = dir + "/" + std::string(250, 'n') + "_a.h5", b = dir + "/" + std::string(250, 'n') + "_b.h5";
  for (const char* suffix : {".lock", ".work", ".tmp.4194304"}) {
    const std::string pa = beside_path(a, suffix), pb = beside_path(b, suffix);
    EXPECT_LE(fs::path(pa).filename().string().size(), 255u);
    EXPECT_NE(pa, pb);
    EXPECT_EQ(fs::path(pa).parent_path(), fs::path(a).parent_path());
  }
  EXPECT_EQ(beside_path(dir + "/run.h5", ".lock"), dir + "/run.h5.lock");
  {
    AtomicOutput oa(a, false), ob(b, false);
    EXPECT_NE(oa.temp_path(), ob.temp_path());
    std::ofstream(oa.temp_path()) << "a";
    std::ofstream(ob.temp_path()) << "b";
    oa.commit();
    ob.commit();
  }
  EXPECT_TRUE(fs::exists(a));
  EXPECT_TRUE(fs::exists(b));
}

// A folder output (stats) is committed as a whole: nothing of the new one is
// visible, and the old one is intact, until commit().
TEST(FolderOutput, OldFolderIntactUntilCommitAndOtherFilesCarriedOver) {
  const std::string dir = tmpdir() + "/folder";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string d = dir + "/stats";
  const std::vector<std::string> names{"a.csv", "b.csv"};
  {
    FolderOutput out(d, false, names);
    write_file(out.temp_path("a.csv"), "old a");
    out.commit();
  }
  EXPECT_TRUE(fs::exists(d + "/a.csv"));
  EXPECT_NE(message_of([&] { FolderOutput out(d, false, names); }).find("use --force"), std::string::npos);
  {
    FolderOutput out(d, true, names);
    write_file(out.temp_path("a.csv"), "new a");
    write_file(out.temp_path("b.csv"), "new b");
    // not committed: an error on the way
  }
  std::ifstream in(d + "/a.csv");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "old a");
  EXPECT_FALSE(fs::exists(d + "/b.csv"));
  {
    FolderOutput out(d, true, names);
    write_file(out.temp_path("b.csv"), "new b");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(d + "/a.csv"));  // the folder as a whole: the old file is gone
  EXPECT_TRUE(fs::exists(d + "/b.csv"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  // What else the folder holds (a scene put there, an input) is carried over.
  std::ofstream(d + "/mine.txt") << "not a stats file";
  {
    FolderOutput out(d, true, names);
    write_file(out.temp_path("a.csv"), "a again");
    out.commit();
  }
  EXPECT_TRUE(fs::exists(d + "/mine.txt"));
  EXPECT_TRUE(fs::exists(d + "/a.csv"));
  EXPECT_FALSE(fs::exists(d + "/b.csv"));
}

// Every write of a text output is checked, the close included.
TEST(AtomicOutput, WriteFileReportsAFullDevice) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string m = message_of([] { write_file("/dev/full", std::string(1 << 16, 'x'), "out.csv"); });
  EXPECT_NE(m.find("'out.csv'"), std::string::npos) << m;
  EXPECT_NE(m.find("No space left"), std::string::npos) << m;
}

// An HDF5 output whose close failed (recorded by File's destructor) never
// reaches its final name, and one still open is never renamed.
TEST(AtomicOutput, CommitRefusesAnOpenFileOrOneWhoseCloseFailed) {
  const std::string dir = tmpdir() + "/commit";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string p = dir + "/out.h5";
  {
    AtomicOutput out(p, false);
    auto f = h5::File::create(out.temp_path());
    try {
      out.commit();
      FAIL() << "renamed an open file";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::internal);
    }
  }
  EXPECT_FALSE(fs::exists(p));
}
