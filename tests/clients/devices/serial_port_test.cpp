// SerialPort on a pseudo-terminal: a line that takes no bytes is an error after the write
// timeout, not a write that waits for ever (the reader's commands must not hang `acquire`).
#include "clients/devices/serial/serial_port.hpp"

#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <string>

namespace colocate::devices {
namespace {

// The master side of a pseudo-terminal that nobody reads: the line fills up and stops.
struct UnreadLine {
  UnreadLine() {
    char name[256] = {};
    EXPECT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
    path = name;
  }
  ~UnreadLine() {
    ::close(master);
    ::close(slave);
  }
  int master = -1, slave = -1;
  std::string path;
};

TEST(SerialPortTest, AWriteTheLineNeverTakesFailsAfterTheWriteTimeoutNamingThePort) {
  UnreadLine line;
  SerialOptions options;
  options.write_timeout = std::chrono::milliseconds(200);
  SerialPort port = SerialPort::Open(line.path, options);
  const std::string a_megabyte(1 << 20, 'P');
  try {
    port.Write(a_megabyte);
    FAIL() << "a megabyte was taken by a line nobody reads";
  } catch (const SerialError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(line.path), std::string::npos) << message;
    EXPECT_NE(message.find("took no byte for 200 ms"), std::string::npos) << message;
    EXPECT_NE(message.find("not reading"), std::string::npos) << message;
  }
}

TEST(SerialPortTest, AShortWriteOnALineThatIsReadSucceeds) {
  UnreadLine line;
  SerialPort port = SerialPort::Open(line.path);
  port.Write("u\r");
  char buffer[8] = {};
  EXPECT_EQ(::read(line.master, buffer, sizeof buffer), 2);
  EXPECT_EQ(std::string(buffer, 2), "u\r");
}

TEST(SerialPortTest, ANonPositiveWriteTimeoutIsRefusedNamingIt) {
  UnreadLine line;
  SerialOptions options;
  options.write_timeout = std::chrono::milliseconds(0);
  try {
    SerialPort::Open(line.path, options);
    FAIL() << "a zero write timeout was accepted";
  } catch (const SerialError& e) {
    EXPECT_NE(std::string(e.what()).find("write_timeout must be positive"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace colocate::devices
