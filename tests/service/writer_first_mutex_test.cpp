// WriterFirstMutex: a writer that waits behind readers goes before readers that come later
// (so a steady stream of tile computations cannot keep an edit out).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "service/writer_first_mutex.h"

namespace terralux::service {
namespace {

TEST(WriterFirstMutex, AWaitingWriterGoesBeforeLaterReaders) {
  WriterFirstMutex m;
  std::atomic<bool> written{false}, laterReaderSawWrite{false};
  m.lock_shared();  // a reader inside
  std::thread writer([&] {
    std::unique_lock lock(m);
    written = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the writer is waiting
  std::thread laterReader([&] {
    std::shared_lock lock(m);
    laterReaderSawWrite = written.load();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(written.load());  // the first reader is still inside
  m.unlock_shared();
  writer.join();
  laterReader.join();
  EXPECT_TRUE(laterReaderSawWrite.load());
}

TEST(WriterFirstMutex, ReadersShareIt) {
  WriterFirstMutex m;
  std::shared_lock a(m);
  std::atomic<bool> second{false};
  std::thread t([&] {
    std::shared_lock b(m);
    second = true;
  });
  t.join();  // would hang if readers excluded each other
  EXPECT_TRUE(second.load());
}

}  // namespace
}  // namespace terralux::service
