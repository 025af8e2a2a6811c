// RedisLeases against a redis-server of the test's own on a loopback port: one holder at a
// time, expiry frees a dead holder's lease, renewal keeps a live one's, only the holder
// releases, and an unreachable server means "compute locally", not a failure.
#include "service/redis_leases.h"

#include "dem_path.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace terralux::service {
namespace {

using namespace std::chrono_literals;
using Acquired = WorkLeases::Acquired;
using State = WorkLeases::State;

// A loopback port free now (the OS's pick), for a server started just after.
int freePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

class RedisLeasesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    port_ = freePort();
    startServer();
  }
  static void startServer() {
    pid_ = fork();
    if (pid_ == 0) {
      const std::string port = std::to_string(port_);
      execlp("redis-server", "redis-server", "--port", port.c_str(), "--bind", "127.0.0.1",
             "--save", "", "--appendonly", "no", "--loglevel", "warning", nullptr);
      _exit(127);
    }
  }
  static void TearDownTestSuite() {
    if (pid_ > 0) stopServer();
  }
  static void stopServer() {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;  // reaped: never signalled again (its pid may be another process's by then)
  }
  void SetUp() override { waitForServer(); }
  void waitForServer() {
    // No redis-server (the child exited at once): every test of the suite is skipped outside
    // CI and fails in CI, which always has it (tests/dem_path.h: one rule for CI).
    if (unavailable_) {
      if (test::inCi()) FAIL() << "redis-server not available (CI is set, and CI always has it)";
      GTEST_SKIP() << "redis-server not available (skipped outside CI)";
    }
    // A new probe each time: one that failed waits a second before it connects again.
    for (int i = 0; i < 200 && !RedisLeases(address(), "probe").reachable(); ++i) {
      int status = 0;
      if (pid_ > 0 && waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        unavailable_ = true;
        if (test::inCi()) FAIL() << "redis-server not available (CI is set, and CI always has it)";
        GTEST_SKIP() << "redis-server not available (skipped outside CI)";
      }
      std::this_thread::sleep_for(20ms);
    }
    ASSERT_TRUE(RedisLeases(address(), "probe").reachable())
        << "redis-server did not start on " << address();
  }
  static std::string address() { return "127.0.0.1:" + std::to_string(port_); }
  // One command through redis-cli, its reply (first line, trimmed).
  static std::string redisCli(const std::string& command) {
    const std::string cmd = "redis-cli -p " + std::to_string(port_) + " " + command;
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[256];
    while (p && std::fgets(buf, sizeof buf, p)) out += buf;
    if (p) pclose(p);
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    return out;
  }
  // Leases of a test of its own (prefix), so that the tests share the server, not keys.
  static std::unique_ptr<RedisLeases> leases(const std::string& holder,
                                             std::chrono::milliseconds lease = 5s) {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return std::make_unique<RedisLeases>(address(), holder, lease, "test:" + test + ":");
  }
  static inline int port_ = 0;
  static inline pid_t pid_ = -1;
  static inline bool unavailable_ = false;
};

TEST_F(RedisLeasesTest, OneHolderAtATime) {
  auto a = leases("a"), b = leases("b");
  EXPECT_EQ(a->acquire("k"), Acquired::held);
  EXPECT_EQ(b->acquire("k"), Acquired::taken);
  EXPECT_EQ(a->acquire("k"), Acquired::taken);  // not reentrant: the process's own flight is
  EXPECT_EQ(b->acquire("other"), Acquired::held);
  EXPECT_EQ(b->state("k"), State::leased);
  a->release("k");
  EXPECT_EQ(b->state("k"), State::free);
  EXPECT_EQ(b->acquire("k"), Acquired::held);
}

TEST_F(RedisLeasesTest, OnlyTheHolderReleases) {
  auto a = leases("a"), b = leases("b");
  ASSERT_EQ(a->acquire("k"), Acquired::held);
  b->release("k");  // b never held it: a's lease stays
  EXPECT_EQ(b->acquire("k"), Acquired::taken);
  EXPECT_EQ(b->state("k"), State::leased);
}

TEST_F(RedisLeasesTest, ExpiryFreesADeadHoldersLease) {
  auto b = leases("b");
  {
    auto a = leases("a", 300ms);
    ASSERT_EQ(a->acquire("k"), Acquired::held);
  }  // a goes without releasing, as a killed replica would: nobody renews its lease
  EXPECT_EQ(b->acquire("k"), Acquired::taken);
  std::this_thread::sleep_for(600ms);
  EXPECT_EQ(b->state("k"), State::free);
  EXPECT_EQ(b->acquire("k"), Acquired::held);
}

TEST_F(RedisLeasesTest, ALiveHolderKeepsItsLease) {
  auto a = leases("a", 400ms), b = leases("b");
  ASSERT_EQ(a->acquire("k"), Acquired::held);
  std::this_thread::sleep_for(1200ms);  // three lifetimes: renewed every third of one
  EXPECT_EQ(b->acquire("k"), Acquired::taken);
  EXPECT_EQ(a->lostLeases(), 0);
}

// A lease lost while its holder stalled (expired, and taken by another) is not renewed over
// the new holder's: the stalled holder's renewal fails (lostLeases), and the new holder's
// lease keeps its own lifetime, not the stalled one's.
TEST_F(RedisLeasesTest, ARenewalAfterExpiryFailsAndNeverExtendsTheNewHoldersLease) {
  auto a = leases("a", 600ms);
  auto b = leases("b", 60s);
  ASSERT_EQ(a->acquire("k"), Acquired::held);
  const std::string key = "test:ARenewalAfterExpiryFailsAndNeverExtendsTheNewHoldersLease:lease:k";
  // As if a had stalled past its lifetime: the lease is gone, and b takes it.
  ASSERT_EQ(redisCli("DEL " + key), "1");
  ASSERT_EQ(b->acquire("k"), Acquired::held);
  for (int i = 0; i < 40 && a->lostLeases() == 0; ++i) std::this_thread::sleep_for(50ms);
  EXPECT_EQ(a->lostLeases(), 1) << "a's renewal of a lease it no longer holds did not fail";
  const long ttl = std::stol(redisCli("PTTL " + key));
  EXPECT_GT(ttl, 30000) << "a's renewal set b's lease to a's lifetime";
  EXPECT_EQ(a->acquire("k"), Acquired::taken);  // b's, still
}

TEST_F(RedisLeasesTest, CachedOnceMarkedAndReleased) {
  auto a = leases("a");
  EXPECT_EQ(a->state("k"), State::free);
  ASSERT_EQ(a->acquire("k"), Acquired::held);
  a->markCached("k");
  EXPECT_EQ(a->state("k"), State::leased);  // a lease comes first: it may be computed again
  a->release("k");
  EXPECT_EQ(a->state("k"), State::cached);
}

TEST_F(RedisLeasesTest, ARestartedServerIsReachedAgainAtOnce) {
  auto a = leases("a");
  ASSERT_EQ(a->acquire("before"), Acquired::held);  // leaves a pooled connection
  stopServer();
  startServer();
  waitForServer();
  // The pooled connection is stale: the command goes again on a new one, not "unavailable".
  EXPECT_EQ(a->acquire("after"), Acquired::held);
}

// Down, then back: a Redis that was refused is probed by the renewal thread after its
// back-off (1 s), and answers again within seconds of coming back.
TEST_F(RedisLeasesTest, ADownServerIsProbedAndUsedAgainWhenItComesBack) {
  auto a = leases("a");
  stopServer();
  EXPECT_EQ(a->acquire("while down"), Acquired::unavailable);
  EXPECT_EQ(a->acquire("still down"), Acquired::unavailable);
  EXPECT_EQ(a->failures(), 1);  // the second call did not try: Redis counts as down
  startServer();
  waitForServer();
  Acquired got = Acquired::unavailable;
  for (int i = 0; i < 80 && got == Acquired::unavailable; ++i) {
    std::this_thread::sleep_for(100ms);
    got = a->acquire("back");
  }
  EXPECT_EQ(got, Acquired::held);
}

// Accepts connections and never answers: a Redis that hangs.
class BlackHole {
 public:
  BlackHole() : fd_(socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    listen(fd_, 64);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] {
      for (;;) {
        const int c = accept(fd_, nullptr, nullptr);
        if (c < 0) return;  // shutdown() below
        std::lock_guard lock(mutex_);
        held_.push_back(c);
      }
    });
  }
  ~BlackHole() {
    shutdown(fd_, SHUT_RDWR);
    thread_.join();
    close(fd_);
    for (int c : held_) close(c);
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::size_t connections() {
    std::lock_guard lock(mutex_);
    return held_.size();
  }

 private:
  int fd_, port_ = 0;
  std::mutex mutex_;
  std::vector<int> held_;  // guarded by mutex_
  std::thread thread_;
};

// 20 cold tiles' leases asked of a Redis that never answers: the first waits out the
// timeout (250 ms), the others are computed locally at once (it used to be a second each).
TEST(RedisLeasesHung, OneCallWaitsThenItCountsAsDown) {
  BlackHole hole;
  RedisLeases leases(hole.address(), "a");
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(leases.acquire("tile " + std::to_string(i)), Acquired::unavailable);
  EXPECT_EQ(leases.state("tile 0"), State::unavailable);
  // One failure, or two where the renewal thread's probe came a second later.
  EXPECT_LE(leases.failures(), 2);
  EXPECT_LE(hole.connections(), 2u);
}

TEST(RedisLeasesUnreachable, ComputesLocally) {
  RedisLeases nobody("127.0.0.1:" + std::to_string(freePort()), "a");
  EXPECT_FALSE(nobody.reachable());
  EXPECT_EQ(nobody.acquire("k"), Acquired::unavailable);
  EXPECT_EQ(nobody.state("k"), State::unavailable);
  nobody.release("k");  // nothing to do, nothing thrown
  nobody.markCached("k");
}

TEST(RedisLeasesAddress, RejectsAMalformedOne) {
  EXPECT_THROW(RedisLeases("localhost", "a"), std::invalid_argument);
  EXPECT_THROW(RedisLeases("localhost:99999", "a"), std::invalid_argument);
  EXPECT_THROW(RedisLeases(":6379", "a"), std::invalid_argument);
}

}  // namespace
}  // namespace terralux::service
