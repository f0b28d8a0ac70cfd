// AtomicOutputFile and the path checks behind it (dynkern/io/paths.hpp):
// where the data of an output path end up, and when two paths are one file.
// References: the file system itself (lstat, the bytes read back).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/paths.hpp"
#include "support/devices.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace dynkern {
namespace {

using testing::read_text;
using testing::TempDir;
using testing::write_text;

void write(const std::string& path, const std::string& text) {
  AtomicOutputFile f(path);
  f.stream() << text;
  f.commit();
}

bool has_temporary(const TempDir& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  }
  return false;
}

TEST(AtomicOutputFile, NothingUntilCommitNothingLeftWithout) {
  TempDir dir;
  write_text(dir.file("a.csv"), "old");
  {
    AtomicOutputFile f(dir.file("a.csv"));
    f.stream() << "new";
    EXPECT_TRUE(has_temporary(dir));
    EXPECT_EQ(read_text(dir.file("a.csv")), "old");
  }
  EXPECT_EQ(read_text(dir.file("a.csv")), "old");
  EXPECT_FALSE(has_temporary(dir));
  write(dir.file("a.csv"), std::string(300000, 'z'));  // larger than the stream buffer
  EXPECT_EQ(read_text(dir.file("a.csv")), std::string(300000, 'z'));
  EXPECT_FALSE(has_temporary(dir));
}

TEST(AtomicOutputFile, WritesThroughSymlinksAndKeepsThem) {
  TempDir dir;
  fs::create_directory(dir.path() / "sub");
  write_text(dir.file("sub/target.csv"), "old");
  fs::create_symlink("sub/target.csv", dir.file("link.csv"));
  write(dir.file("link.csv"), "new");
  EXPECT_TRUE(fs::is_symlink(dir.file("link.csv")));
  EXPECT_EQ(read_text(dir.file("sub/target.csv")), "new");
  // A dangling link: the file is created where it points; a chain of two.
  fs::create_symlink("sub/made.csv", dir.file("dangling.csv"));
  fs::create_symlink("dangling.csv", dir.file("chain.csv"));
  write(dir.file("chain.csv"), "made");
  EXPECT_EQ(read_text(dir.file("sub/made.csv")), "made");
  EXPECT_TRUE(fs::is_symlink(dir.file("chain.csv")));
  EXPECT_FALSE(has_temporary(dir));
}

TEST(AtomicOutputFile, DevicesAreWrittenInPlace) {
  TempDir dir;
  const std::string null = testing::private_device(dir, "null", 3);
  EXPECT_EQ(resolve_output(null).kind, OutputKind::Device);
  write(null, "discarded");
  EXPECT_TRUE(fs::is_character_file(null));
  EXPECT_FALSE(has_temporary(dir));
  const OutputTarget out = resolve_output("-");
  EXPECT_EQ(out.kind, OutputKind::Stream);
  EXPECT_EQ(out.fd, 1);
  EXPECT_EQ(resolve_output("/dev/stdout").fd, 1);
  EXPECT_EQ(resolve_output("/dev/stderr").fd, 2);
  EXPECT_THROW(resolve_output("/dev/fd/987"), IoError);  // not open
}

TEST(AtomicOutputFile, WriteErrorsSayWhy) {
  TempDir dir;
  const std::string full = testing::private_device(dir, "full", 7);
  try {
    write(full, std::string(100000, 'x'));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write '" + full + "': No space left on device");
  }
  EXPECT_TRUE(fs::is_character_file(full));
  fs::create_directory(dir.path() / "d");
  EXPECT_THROW(AtomicOutputFile(dir.file("d")), IoError);
  EXPECT_THROW(AtomicOutputFile(dir.file("missing/x.csv")), IoError);
  try {
    AtomicOutputFile f(dir.file("missing/x.csv"));
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST(AtomicOutputFile, StaleTemporariesOfDeadProcessesRemoved) {
  TempDir dir;
  write_text(dir.file("a.csv.tmp.2147483646.3"), "dead");  // no process has this pid
  write_text(dir.file("a.csv.tmp.1.0"), "alive");          // pid 1 always exists
  write_text(dir.file("b.csv.tmp.2147483646.0"), "other target");
  write(dir.file("a.csv"), "x");
  EXPECT_FALSE(fs::exists(dir.file("a.csv.tmp.2147483646.3")));
  EXPECT_TRUE(fs::exists(dir.file("a.csv.tmp.1.0")));
  EXPECT_TRUE(fs::exists(dir.file("b.csv.tmp.2147483646.0")));
}

TEST(AtomicOutputFile, CommitAllFinishesEveryFileBeforeRenamingAny) {
  TempDir dir;
  write_text(dir.file("a.csv"), "old a");
  AtomicOutputFile a(dir.file("a.csv"));
  AtomicOutputFile full(testing::private_device(dir, "full", 7));
  a.stream() << "new a";
  full.stream() << std::string(100000, 'x');
  EXPECT_THROW(commit_all({&a, &full}), IoError);
  EXPECT_EQ(read_text(dir.file("a.csv")), "old a");  // not replaced: the other write failed
}

TEST(FileIdentity, SpellingsHardLinksAndLinksAreOneFile) {
  TempDir dir;
  fs::create_directory(dir.path() / "s");
  write_text(dir.file("s/v.csv"), "v");
  fs::create_hard_link(dir.file("s/v.csv"), dir.file("hard.csv"));
  fs::create_symlink("s/v.csv", dir.file("link.csv"));
  const FileIdentity v = file_identity(dir.file("s/v.csv"));
  EXPECT_TRUE(v.exists);
  for (const char* other : {"s/./v.csv", "s/../s/v.csv", "hard.csv", "link.csv"}) {
    EXPECT_TRUE(output_identity(resolve_output(dir.file(other))).same_file(v)) << other;
  }
  write_text(dir.file("w.csv"), "w");
  EXPECT_FALSE(output_identity(resolve_output(dir.file("w.csv"))).same_file(v));
  // Two new files: the same when they resolve to one path.
  const FileIdentity n1 = output_identity(resolve_output(dir.file("s/new.csv")));
  const FileIdentity n2 = output_identity(resolve_output(dir.file("s/../s/./new.csv")));
  EXPECT_FALSE(n1.exists);
  EXPECT_TRUE(n1.same_file(n2));
  EXPECT_FALSE(n1.same_file(output_identity(resolve_output(dir.file("new.csv")))));
}

TEST(FileIdentity, RegularFilesOnlyAsInputs) {
  TempDir dir;
  write_text(dir.file("a"), "a");
  EXPECT_NO_THROW(require_regular_file(dir.file("a")));
  EXPECT_THROW(require_regular_file(dir.path().string()), IoError);
  EXPECT_THROW(require_regular_file("/dev/zero"), IoError);
  EXPECT_THROW(require_regular_file(dir.file("missing")), IoError);
}

}  // namespace
}  // namespace dynkern
