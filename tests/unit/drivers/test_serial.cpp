// Serial port layer against a pseudo-terminal peer: raw bytes both ways,
// non-blocking reads, error classification, unplug (master closed) seen as
// a disconnection, and a reopen through the same symlink after a replug.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "gpt/serial/latest.hpp"
#include "gpt/serial/port.hpp"
#include "gpt/serial/pty.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace gpt::serial;

namespace {

std::string temp_link(const char* tag) {
  const fs::path dir = gpt::test::process_dir("gpt-serial-test");
  return (dir / tag).string();
}

// Read whatever arrives within timeout_s, up to want bytes.
std::vector<std::uint8_t> read_some(Port& p, std::size_t want, double timeout_s) {
  std::vector<std::uint8_t> got;
  std::uint8_t buf[256];
  for (int i = 0; i < 100 && got.size() < want; ++i) {
    if (p.wait_readable(timeout_s / 100) != IoStatus::kOk) continue;
    const IoResult r = p.read(buf, sizeof buf);
    got.insert(got.end(), buf, buf + r.bytes);
  }
  return got;
}

}  // namespace

TEST(SerialErrno, Classification) {
  EXPECT_EQ(classify_errno(EAGAIN), IoStatus::kWouldBlock);
  EXPECT_EQ(classify_errno(EINTR), IoStatus::kWouldBlock);
  for (int e : {EIO, ENODEV, ENXIO, EBADF, EPIPE}) EXPECT_EQ(classify_errno(e), IoStatus::kDisconnected) << e;
  EXPECT_EQ(classify_errno(EACCES), IoStatus::kError);
  EXPECT_EQ(classify_errno(EINVAL), IoStatus::kError);
}

TEST(SerialBaud, SupportedRates) {
  for (int b : {0, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600}) EXPECT_TRUE(baud_supported(b)) << b;
  for (int b : {-1, 1, 300, 4800, 100000, 1000000}) EXPECT_FALSE(baud_supported(b)) << b;
}

TEST(SerialPort, OpenMissingPathNamesIt) {
  Port p;
  EXPECT_EQ(p.open({"/nonexistent/ttyGPT0", 115200}), IoStatus::kDisconnected);
  EXPECT_FALSE(p.is_open());
  EXPECT_NE(p.error().find("/nonexistent/ttyGPT0"), std::string::npos) << p.error();
  EXPECT_NE(p.error().find("No such file"), std::string::npos) << p.error();
}

TEST(SerialPort, RefusesANonTerminal) {
  Port p;
  EXPECT_NE(p.open({"/dev/null", 0}), IoStatus::kOk);
  EXPECT_FALSE(p.is_open());
  EXPECT_NE(p.error().find("/dev/null"), std::string::npos) << p.error();
}

TEST(SerialPort, RefusesAnUnsupportedBaud) {
  PtyMaster m;
  ASSERT_TRUE(m.open()) << m.error();
  Port p;
  EXPECT_EQ(p.open({m.slave_path(), 12345}), IoStatus::kError);
  EXPECT_NE(p.error().find("12345"), std::string::npos);
}

TEST(SerialPort, RawBytesBothWaysAndNonBlocking) {
  PtyMaster m;
  const std::string link = temp_link("raw");
  ASSERT_TRUE(m.open(link)) << m.error();
  Port p;
  ASSERT_EQ(p.open({link, 115200}), IoStatus::kOk) << p.error();

  // Nothing there: a read returns at once.
  std::uint8_t buf[16];
  EXPECT_EQ(p.read(buf, sizeof buf).status, IoStatus::kWouldBlock);
  EXPECT_EQ(p.wait_readable(0.01), IoStatus::kTimeout);

  // Every byte value passes unchanged (flow-control, CR, DEL, NUL included).
  std::vector<std::uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<std::uint8_t>(i);
  std::size_t off = 0;
  while (off < all.size()) off += m.write(all.data() + off, all.size() - off).bytes;
  EXPECT_EQ(read_some(p, 256, 2.0), all);

  const std::uint8_t back[] = {0x7E, 0x00, 0x11, 0x13, 0x0D, 0x0A};
  const IoResult w = p.write_all(back, sizeof back, 1.0);
  EXPECT_EQ(w.status, IoStatus::kOk);
  EXPECT_EQ(w.bytes, sizeof back);
  std::vector<std::uint8_t> got;
  for (int i = 0; i < 100 && got.size() < sizeof back; ++i) {
    (void)m.wait_readable(0.01);
    const IoResult r = m.read(buf, sizeof buf);
    got.insert(got.end(), buf, buf + r.bytes);
  }
  EXPECT_EQ(got, std::vector<std::uint8_t>(back, back + sizeof back));
}

TEST(SerialPort, UnplugIsADisconnectionAndReplugReopens) {
  PtyMaster m;
  const std::string link = temp_link("unplug");
  ASSERT_TRUE(m.open(link)) << m.error();
  Port p;
  ASSERT_EQ(p.open({link, 0}), IoStatus::kOk) << p.error();
  const std::string first = m.slave_path();

  m.close();  // the cable is pulled
  EXPECT_EQ(p.wait_readable(1.0), IoStatus::kDisconnected);
  std::uint8_t b[4];
  EXPECT_EQ(p.read(b, sizeof b).status, IoStatus::kDisconnected);
  p.close();
  EXPECT_EQ(p.read(b, sizeof b).status, IoStatus::kClosed);

  ASSERT_TRUE(m.open(link)) << m.error();  // plugged back in: a new pty behind the same name
  ASSERT_EQ(p.open({link, 0}), IoStatus::kOk) << p.error();
  const std::uint8_t hello[] = {1, 2, 3};
  (void)m.write(hello, sizeof hello);
  EXPECT_EQ(read_some(p, 3, 2.0), std::vector<std::uint8_t>({1, 2, 3}));
  m.remove();
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
  (void)first;
}

TEST(SerialLatest, NewestValueAndNothingBeforeTheFirst) {
  struct S {
    double t;
    std::uint32_t a, b;
  };
  Latest<S> l;
  S out{};
  EXPECT_FALSE(l.read(out));
  l.write({1.0, 2, 3});
  l.write({4.0, 5, 6});
  ASSERT_TRUE(l.read(out));
  EXPECT_EQ(out.t, 4.0);
  EXPECT_EQ(out.a, 5u);
  EXPECT_EQ(out.b, 6u);
  EXPECT_EQ(l.versions(), 2u);
}
