#include "iso8601.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace terralux::options {

namespace {
// Days from 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's algorithm).
long daysFromCivil(long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long>(doe) - 719468;
}

}  // namespace

double parseIso8601(const std::string& s) {
  int y, mo, d, h, mi, consumed = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d%n", &y, &mo, &d, &h, &mi, &consumed) != 5)
    throw std::invalid_argument("time '" + s + "' is not ISO 8601 (YYYY-MM-DDTHH:MM[:SS]Z)");
  double sec = 0;
  std::size_t pos = static_cast<std::size_t>(consumed);
  if (pos < s.size() && s[pos] == ':') {
    std::size_t used = 0;
    try {
      sec = std::stod(s.substr(pos + 1), &used);
    } catch (const std::exception&) {
      throw std::invalid_argument("time '" + s + "': bad seconds");
    }
    pos += 1 + used;
  }
  int offsetMin = 0;
  if (pos < s.size() && (s[pos] == 'Z' || s[pos] == 'z')) {
    ++pos;
  } else if (pos < s.size() && (s[pos] == '+' || s[pos] == '-')) {
    int oh = 0, om = 0, n = 0;
    if (std::sscanf(s.c_str() + pos + 1, "%2d:%2d%n", &oh, &om, &n) != 2)
      throw std::invalid_argument("time '" + s + "': bad UTC offset (use +HH:MM)");
    if (oh < 0 || oh > 23 || om < 0 || om > 59)
      throw std::invalid_argument("time '" + s + "': UTC offset out of range (+HH:MM)");
    offsetMin = (s[pos] == '-' ? -1 : 1) * (oh * 60 + om);
    pos += 1 + static_cast<std::size_t>(n);
  } else {
    throw std::invalid_argument("time '" + s + "' needs a UTC offset: Z or +HH:MM");
  }
  if (pos != s.size()) throw std::invalid_argument("time '" + s + "': trailing characters");
  // The month's own length (leap years too), and seconds that are a number.
  static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (mo < 1 || mo > 12 || d < 1 || d > kDays[mo - 1] + (mo == 2 && leap) || h < 0 || h > 23 ||
      mi < 0 || mi > 59 || !std::isfinite(sec) || sec < 0 || sec >= 61)
    throw std::invalid_argument("time '" + s + "': field out of range");
  const double days = static_cast<double>(daysFromCivil(y, static_cast<unsigned>(mo),
                                                        static_cast<unsigned>(d)));
  return days * 86400.0 + h * 3600.0 + mi * 60.0 + sec - offsetMin * 60.0;
}

std::string formatIso8601(double unixSeconds) {
  const std::time_t t = static_cast<std::time_t>(std::floor(unixSeconds));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace terralux::options
