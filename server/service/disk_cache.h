// Horizons on disk, so that a restarted server (or another replica sharing the folder) does
// not compute them again. Files are written under a temporary name and renamed; each carries
// a checksum, and a file that does not match is deleted and recomputed, never served.
#pragma once

#include <atomic>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "engine/heightfield.h"
#include "engine/horizon.h"

namespace terralux::service {

class DiskCache {
 public:
  // Creates the folder. budgetBytes: what its cache files may hold together (0: no bound).
  // After each store the folder holds at most that (least recently used files go first); an
  // entry larger than the whole budget is not stored (it is recomputed when next asked).
  explicit DiskCache(std::filesystem::path dir, std::uintmax_t budgetBytes = 0);

  // The horizons stored under `key` if present, intact and of this shape.
  std::optional<HorizonField> load(const std::string& key, int directions, int width,
                                   int height);
  // Whether it was stored (not: over the budget, or a write that failed).
  bool store(const std::string& key, const HorizonField& horizons);
  std::filesystem::path pathFor(const std::string& key) const;
  int corruptFiles() const { return corrupt_.load(); }
  int evictions() const;  // files removed for the budget by this process
  int oversized() const { return oversized_.load(); }  // entries not stored: over the budget
  int failedStores() const { return failedStores_.load(); }  // writes that failed (a full disk)
  // Bytes the folder's cache files hold now (every process's, temporary files left out).
  std::uintmax_t bytesOnDisk() const;

 private:
  void evict(const std::filesystem::path& newest);
  std::filesystem::path dir_;
  std::uintmax_t budget_;
  std::atomic<int> corrupt_{0};  // loads on any worker count damaged files at once
  std::atomic<int> oversized_{0};
  std::atomic<int> failedStores_{0};
  mutable std::mutex evictMutex_;  // one eviction at a time in this process
  int evictions_ = 0;              // guarded by evictMutex_
};

// 64-bit hash of bytes (FNV-1a over 8-byte words), for cache keys and file checksums.
std::uint64_t hashBytes(const void* data, std::size_t size, std::uint64_t seed = 0);

// A key for horizons computed by `method` on `field`: everything the result depends on, so
// that no edit, replaced raster or other setting can be served stale. It hashes the heights,
// voids and cell size, every horizon option, the method's name, the cache format's version,
// and `context`: a hash of whatever else the caller's computation read (for windowed tiles,
// the far field's levels and where the window lies in them).
std::string horizonKey(const std::string& terrain, int level, const Heightfield& field,
                       const HorizonOptions& options, std::string_view method = "sweep",
                       std::uint64_t context = 0);

}  // namespace terralux::service
