#include "service/redis_leases.h"

#include <hiredis/hiredis.h>

#include <cerrno>
#include <cstdio>
#include <stdexcept>

namespace terralux::service {

namespace {

// Only the holder extends or frees a lease: a stalled holder whose lease expired and was
// taken by another must not extend or delete the new holder's.
constexpr const char* kRenew =
    "if redis.call('get', KEYS[1]) == ARGV[1] then "
    "return redis.call('pexpire', KEYS[1], ARGV[2]) else return 0 end";
constexpr const char* kRelease =
    "if redis.call('get', KEYS[1]) == ARGV[1] then "
    "return redis.call('del', KEYS[1]) else return 0 end";
// A lease first: an entry recorded as cached whose file was evicted is being computed again.
constexpr const char* kState =
    "if redis.call('exists', KEYS[1]) == 1 then return 1 "
    "elseif redis.call('exists', KEYS[2]) == 1 then return 2 else return 0 end";
// The index is a hint (the file may be evicted), kept a day after its last write.
constexpr const char* kIndexSeconds = "86400";

timeval timeout(std::chrono::milliseconds ms) {
  return {static_cast<time_t>(ms.count() / 1000),
          static_cast<suseconds_t>(ms.count() % 1000 * 1000)};
}

}  // namespace

void RedisLeases::Free::operator()(redisContext* c) const { redisFree(c); }
void RedisLeases::ReplyFree::operator()(redisReply* r) const { freeReplyObject(r); }

RedisLeases::RedisLeases(const std::string& address, std::string holder,
                         std::chrono::milliseconds lease, std::string prefix)
    : holder_(std::move(holder)), lease_(lease), prefix_(std::move(prefix)) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size())
    throw std::invalid_argument("--redis needs HOST:PORT, got '" + address + "'");
  host_ = address.substr(0, colon);
  try {
    port_ = std::stoi(address.substr(colon + 1));
  } catch (const std::exception&) {
    port_ = 0;
  }
  if (port_ < 1 || port_ > 65535)
    throw std::invalid_argument("--redis: bad port in '" + address + "'");
  renewer_ = std::thread([this] { renewLoop(); });
}

RedisLeases::~RedisLeases() {
  {
    std::lock_guard lock(heldMutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  renewer_.join();
}

void RedisLeases::failed(const char* what, const char* error, bool probe) {
  ++failures_;
  std::chrono::milliseconds wait;
  const bool wasDown = down_.exchange(true);
  {
    std::lock_guard lock(poolMutex_);
    idle_.clear();  // connections to a Redis that failed are not reused
    // The first failure waits 1 s, and only a probe's failure doubles the wait: workers that
    // time out together once do not push it to 30 s.
    if (wasDown && !probe) return;
    if (!wasDown) backoff_ = std::chrono::seconds(1);
    wait = backoff_;
    retryAt_ = std::chrono::steady_clock::now() + backoff_;
    if (wasDown)
      backoff_ = std::min<std::chrono::milliseconds>(backoff_ * 2, std::chrono::seconds(30));
  }
  if (!wasDown)
    std::fprintf(stderr,
                 "terralux-server: redis %s:%d: %s failed (%s); computing locally "
                 "until it answers (next try in %lld ms)\n",
                 host_.c_str(), port_, what, error, static_cast<long long>(wait.count()));
}

RedisLeases::Connection RedisLeases::connect(bool& pooled, bool probe) {
  {
    std::lock_guard lock(poolMutex_);
    pooled = !idle_.empty();
    if (pooled) {
      Connection c = std::move(idle_.back());
      idle_.pop_back();
      return c;
    }
    if (std::chrono::steady_clock::now() < retryAt_) return nullptr;
  }
  // 250 ms at most for anything (Redis answers in well under a millisecond on a LAN): a hung
  // server delays one call, then counts as down.
  const timeval limit = timeout(std::chrono::milliseconds(250));
  Connection c(redisConnectWithTimeout(host_.c_str(), port_, limit));
  if (!c || c->err) {
    failed("connecting", c ? c->errstr : "out of memory", probe);
    return nullptr;
  }
  redisSetTimeout(c.get(), limit);
  return c;
}

RedisLeases::Reply RedisLeases::command(const std::vector<std::string>& args, bool probe) {
  if (down_ && !probe) return nullptr;  // the renewal thread probes; callers compute locally
  std::vector<const char*> argv;
  std::vector<std::size_t> lengths;
  for (const std::string& a : args) {
    argv.push_back(a.data());
    lengths.push_back(a.size());
  }
  Connection c;
  Reply r;
  // Twice at most: a pooled connection may be stale (Redis restarted since it was used: the
  // server closed it, or resets it); the command then never ran, and goes again on a new
  // connection. A timeout is not retried: the command may have run (a SET NX that did would
  // answer "taken" to its own holder).
  for (int attempt = 0; attempt < 2; ++attempt) {
    bool pooled = false;
    c = connect(pooled, probe);
    if (!c) return nullptr;
    r.reset(static_cast<redisReply*>(
        redisCommandArgv(c.get(), static_cast<int>(argv.size()), argv.data(), lengths.data())));
    const bool closed = c->err == REDIS_ERR_EOF ||
                        (c->err == REDIS_ERR_IO && (errno == ECONNRESET || errno == EPIPE));
    if (r || !pooled || !closed) break;  // a new connection that fails: Redis is down
    std::lock_guard lock(poolMutex_);
    idle_.clear();  // the others date from before the break too
  }
  if (!r || r->type == REDIS_REPLY_ERROR) {
    // A broken connection is dropped (the next command connects again); an error reply
    // (a script refused, a server out of memory) leaves it usable.
    if (r) {
      // An error reply: Redis answers, the command was refused (logged once a minute).
      ++failures_;
      const auto now = std::chrono::steady_clock::now();
      std::lock_guard lock(poolMutex_);
      if (now >= refusalLoggedAt_ + std::chrono::minutes(1)) {
        refusalLoggedAt_ = now;
        std::fprintf(stderr, "terralux-server: redis %s:%d refused %s: %s\n", host_.c_str(),
                     port_, args.front().c_str(), r->str);
      }
      idle_.push_back(std::move(c));
    } else {
      failed(args.front().c_str(), c->errstr, probe);
    }
    return nullptr;
  }
  {
    std::lock_guard lock(poolMutex_);
    backoff_ = std::chrono::seconds(1);
    idle_.push_back(std::move(c));
  }
  if (down_.exchange(false))
    std::fprintf(stderr, "terralux-server: redis %s:%d answers again; sharing work\n",
                 host_.c_str(), port_);
  return r;
}

bool RedisLeases::reachable() {
  const Reply r = command({"PING"}, true);
  return r != nullptr;
}

WorkLeases::Acquired RedisLeases::acquire(const std::string& key) {
  const std::string k = leaseKey(key);
  const Reply r = command({"SET", k, holder_, "NX", "PX", std::to_string(lease_.count())});
  if (!r) return Acquired::unavailable;
  if (r->type == REDIS_REPLY_NIL) return Acquired::taken;
  {
    std::lock_guard lock(heldMutex_);
    held_.insert(k);
  }
  return Acquired::held;
}

void RedisLeases::release(const std::string& key) {
  const std::string k = leaseKey(key);
  {
    std::lock_guard lock(heldMutex_);
    held_.erase(k);
  }
  command({"EVAL", kRelease, "1", k, holder_});
}

void RedisLeases::markCached(const std::string& key) {
  command({"SET", cachedKey(key), "1", "EX", kIndexSeconds});
}

WorkLeases::State RedisLeases::state(const std::string& key) {
  const Reply r = command({"EVAL", kState, "2", leaseKey(key), cachedKey(key)});
  if (!r || r->type != REDIS_REPLY_INTEGER) return State::unavailable;
  return r->integer == 1 ? State::leased : r->integer == 2 ? State::cached : State::free;
}

void RedisLeases::renewLoop() {
  // Leases renewed every third of their lifetime; a Redis that is down probed every second
  // at most (command() waits out the back-off).
  const auto renewEvery = lease_ / 3;
  const auto tick = std::min<std::chrono::milliseconds>(renewEvery, std::chrono::seconds(1));
  auto renewed = std::chrono::steady_clock::now();
  std::unique_lock lock(heldMutex_);
  for (;;) {
    wake_.wait_for(lock, tick, [this] { return stopping_; });
    if (stopping_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool renew = now - renewed >= renewEvery - tick / 8;
    if (renew) renewed = now;
    const std::vector<std::string> keys = renew ? std::vector<std::string>(held_.begin(), held_.end())
                                                : std::vector<std::string>{};
    lock.unlock();  // acquire() and release() go on while Redis answers
    if (down_) command({"PING"}, true);
    for (const std::string& k : keys) {
      const Reply r = command({"EVAL", kRenew, "1", k, holder_, std::to_string(lease_.count())});
      if (r && r->type == REDIS_REPLY_INTEGER && r->integer == 0) {
        // Expired (this process stalled past its lifetime) or taken over: whoever holds it
        // now computes too; both store the same bytes, renamed into place.
        bool stillHeld = false;
        {
          std::lock_guard relock(heldMutex_);
          stillHeld = held_.erase(k) > 0;
        }
        if (stillHeld) ++lost_;
      }
    }
    lock.lock();
  }
}

}  // namespace terralux::service
