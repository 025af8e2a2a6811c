#include "service/disk_cache.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <tuple>
#include <vector>

#include "geo/regular_file.h"

namespace terralux::service {

namespace {
constexpr char kMagic[8] = {'T', 'L', 'X', 'H', 'O', 'R', '1', '\n'};
constexpr const char* kSuffix = ".horizons";

// Marks a file as just used. Set from the clock rather than left to the kernel, whose file
// times advance by whole ticks (several stores within one would tie). Errors are ignored:
// another process may have removed the file.
void touch(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::last_write_time(path, std::filesystem::file_time_type::clock::now(), ec);
}

struct CacheFile {
  std::filesystem::file_time_type used;
  std::filesystem::path path;
  std::uintmax_t bytes;
};

// The folder's cache files now; ones that vanish while it is read are left out.
std::vector<CacheFile> cacheFiles(const std::filesystem::path& dir) {
  std::vector<CacheFile> files;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const auto& path = it->path();
    if (path.extension() != kSuffix) continue;
    std::error_code fileEc;
    const auto bytes = std::filesystem::file_size(path, fileEc);
    if (fileEc) continue;
    const auto used = std::filesystem::last_write_time(path, fileEc);
    if (fileEc) continue;
    files.push_back({used, path, bytes});
  }
  return files;
}

struct Header {
  char magic[8];
  std::int32_t directions, width, height, reserved;
  std::uint64_t checksum;  // of the payload: azimuths then angles
};
}  // namespace

std::uint64_t hashBytes(const void* data, std::size_t size, std::uint64_t seed) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 1469598103934665603ull ^ seed;
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 1099511628211ull;
    h ^= h >> 29;
  }
  for (; i < size; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::string horizonKey(const std::string& terrain, int level, const Heightfield& f,
                       const HorizonOptions& o, std::string_view method, std::uint64_t context) {
  std::uint64_t h = hashBytes(kMagic, sizeof kMagic);  // the format's version
  h = hashBytes(method.data(), method.size(), h);
  h = hashBytes(f.heights().data(), f.size() * sizeof(float), h);
  h = hashBytes(f.voidMask().data(), f.size(), h);
  const double params[12] = {f.dx(),
                             f.dy(),
                             static_cast<double>(f.width()),
                             static_cast<double>(f.height()),
                             static_cast<double>(o.directions),
                             o.max_distance,
                             o.dropCoefficient(),
                             o.reference_step,
                             o.scan_cells,
                             o.seed_far_azimuths[0],
                             o.seed_far_azimuths[1],
                             o.azimuth_offset};
  h = hashBytes(params, sizeof params, h);
  h = hashBytes(&context, sizeof context, h);
  std::string safe;
  for (char c : terrain) safe += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  char buf[64];
  std::snprintf(buf, sizeof buf, "-L%d-%016llx", level, static_cast<unsigned long long>(h));
  return safe + buf;
}

DiskCache::DiskCache(std::filesystem::path dir, std::uintmax_t budgetBytes)
    : dir_(std::move(dir)), budget_(budgetBytes) {
  std::filesystem::create_directories(dir_);
  // Temporary files left by writers that died (killed mid-write): none takes an hour.
  std::error_code ec;
  const auto old = std::filesystem::file_time_type::clock::now() - std::chrono::hours(1);
  for (const auto& e : std::filesystem::directory_iterator(dir_, ec))
    if (e.path().extension() == ".tmp" && e.last_write_time(ec) < old)
      std::filesystem::remove(e.path(), ec);
}

std::filesystem::path DiskCache::pathFor(const std::string& key) const {
  return dir_ / (key + kSuffix);
}

int DiskCache::evictions() const {
  std::lock_guard lock(evictMutex_);
  return evictions_;
}

std::uintmax_t DiskCache::bytesOnDisk() const {
  std::uintmax_t total = 0;
  for (const CacheFile& f : cacheFiles(dir_)) total += f.bytes;
  return total;
}

void DiskCache::evict(const std::filesystem::path& newest) {
  if (budget_ == 0) return;
  std::lock_guard lock(evictMutex_);
  std::vector<CacheFile> files = cacheFiles(dir_);
  std::uintmax_t total = 0;
  for (const CacheFile& f : files) total += f.bytes;
  if (total <= budget_) return;
  std::sort(files.begin(), files.end(), [](const CacheFile& a, const CacheFile& b) {
    return std::tie(a.used, a.path) < std::tie(b.used, b.path);
  });
  for (const CacheFile& f : files) {
    if (total <= budget_) break;
    if (f.path == newest) continue;
    std::error_code ec;
    // Gone already (another replica evicted it) counts as removed; readers holding it open
    // keep reading the old file.
    if (std::filesystem::remove(f.path, ec)) ++evictions_;
    total -= f.bytes;
  }
}

std::optional<HorizonField> DiskCache::load(const std::string& key, int directions, int width,
                                            int height) {
  const auto path = pathFor(key);
  // Without blocking, and regular files only: a FIFO (or a device) in the folder is damage
  // to recompute past, never a read to wait on for ever.
  bool notRegular = false;
  std::optional<geo::RegularFile> in = geo::RegularFile::open(path, &notRegular);
  if (!in && !notRegular) return std::nullopt;  // not there (or gone): a miss
  Header hdr{};
  HorizonField field(directions, width, height);
  std::vector<double> azimuths(directions);
  const std::size_t bytes = field.texels() * directions * sizeof(float);
  const std::size_t fileBytes = sizeof hdr + azimuths.size() * sizeof(double) + bytes;
  bool ok = in && in->size() == fileBytes && in->read(&hdr, sizeof hdr) &&
            std::memcmp(hdr.magic, kMagic, 8) == 0 && hdr.directions == directions &&
            hdr.width == width && hdr.height == height &&
            in->read(azimuths.data(), directions * sizeof(double)) &&
            in->read(field.plane(0).data(), bytes);
  if (ok) {
    std::uint64_t sum = hashBytes(azimuths.data(), directions * sizeof(double));
    sum = hashBytes(field.plane(0).data(), bytes, sum);
    ok = sum == hdr.checksum;
  }
  if (!ok) {
    ++corrupt_;
    std::fprintf(stderr, "terralux-server: cache file %s is %s; recomputing\n", path.c_str(),
                 notRegular ? "not a regular file" : "damaged");
    in.reset();
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return std::nullopt;
  }
  for (int k = 0; k < directions; ++k) field.setAzimuth(k, azimuths[k]);
  if (budget_ > 0) touch(path);  // most recently used: the last to be evicted
  return field;
}

bool DiskCache::store(const std::string& key, const HorizonField& h) {
  const auto path = pathFor(key);
  // A name of this writer's own: two writers of one key (replicas without a lease, or a
  // holder stalled past its lease) must not write into one temporary file.
  static std::atomic<unsigned> serial{0};
  const auto tmp = path.string() + "." + std::to_string(getpid()) + "." +
                   std::to_string(serial++) + ".tmp";
  std::vector<double> azimuths(h.directions());
  for (int k = 0; k < h.directions(); ++k) azimuths[k] = h.azimuth(k);
  const std::size_t bytes = h.texels() * h.directions() * sizeof(float);
  if (budget_ > 0 && sizeof(Header) + azimuths.size() * sizeof(double) + bytes > budget_) {
    // Kept, it would take the folder over its bound by itself, evicting everything else.
    if (oversized_++ == 0)
      std::fprintf(stderr, "terralux-server: a horizon entry of %zu bytes is over the disk "
                   "cache's budget of %ju bytes: not stored (raise --cache-dir-mb)\n",
                   bytes, static_cast<std::uintmax_t>(budget_));
    return false;
  }
  Header hdr{};
  std::memcpy(hdr.magic, kMagic, 8);
  hdr.directions = h.directions();
  hdr.width = h.width();
  hdr.height = h.height();
  hdr.checksum = hashBytes(h.plane(0).data(), bytes,
                           hashBytes(azimuths.data(), azimuths.size() * sizeof(double)));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(&hdr), sizeof hdr);
    out.write(reinterpret_cast<const char*>(azimuths.data()), azimuths.size() * sizeof(double));
    out.write(reinterpret_cast<const char*>(h.plane(0).data()), static_cast<std::streamsize>(bytes));
    out.close();  // the last bytes are written here: a full disk may fail only now
    if (out.fail()) {
      const int why = errno;
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      // The first failure, then one line in 100: a full disk fails every store.
      const int n = ++failedStores_;
      if (n == 1 || n % 100 == 0)
        std::fprintf(stderr, "terralux-server: cannot write cache file %s: %s (%d stores failed "
                     "so far; horizons are computed, not kept)\n",
                     tmp.c_str(), why ? std::strerror(why) : "write error", n);
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);  // atomic: readers see the old file or the new
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return false;
  }
  if (budget_ > 0) {
    touch(path);
    evict(path);
  }
  return true;
}

}  // namespace terralux::service
