#include "amr/traffic/arbiter_journal.hpp"

#include <array>
#include <charconv>
#include <cstdio>

namespace amr::traffic {
namespace {

std::uint32_t crc32(std::string_view data) noexcept {
  static const std::array<std::uint32_t, 256> kTable = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) {
        c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      }
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  for (const char ch : data) {
    c = kTable[(c ^ static_cast<unsigned char>(ch)) & 0xFFU] ^ (c >> 8);
  }
  return c ^ 0xFFFFFFFFU;
}

/// Ids may hold any byte; space, '%', control characters and non-ASCII become %XX.
std::string escape(std::string_view s) {
  std::string out;
  if (s.empty()) {
    return "%";  // an empty field must still be one token
  }
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u <= 0x20 || u >= 0x7F || ch == '%') {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

bool unescape(std::string_view s, std::string& out) {
  out.clear();
  if (s == "%") {
    return true;
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) {
      return false;
    }
    unsigned value = 0;
    const auto r = std::from_chars(s.data() + i + 1, s.data() + i + 3, value, 16);
    if (r.ec != std::errc{} || r.ptr != s.data() + i + 3) {
      return false;
    }
    out += static_cast<char>(value);
    i += 2;
  }
  return true;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = s.find(' ', start);
    if (end == std::string_view::npos) {
      parts.push_back(s.substr(start));
      break;
    }
    parts.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

bool parse_u64(std::string_view s, std::uint64_t& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size() && !s.empty();
}

}  // namespace

std::string ArbiterJournal::encode(const JournalRecord& r) {
  std::string body;
  switch (r.kind) {
    case JournalRecord::Kind::cursor:
      body = "cursor " + escape(r.robot_id) + " " + std::to_string(r.cursor.session) + " " +
             std::to_string(r.cursor.seq);
      break;
    case JournalRecord::Kind::grant:
      body = "grant " + escape(r.region_id) + " " + escape(r.robot_id);
      break;
    case JournalRecord::Kind::free:
      body = "free " + escape(r.region_id);
      break;
  }
  char crc[9];
  std::snprintf(crc, sizeof crc, "%08x", crc32(body));
  return std::string(crc) + " " + body + "\n";
}

bool ArbiterJournal::decode(std::string_view line, JournalRecord& out) {
  if (line.size() < 10 || line[8] != ' ') {
    return false;
  }
  std::uint32_t crc = 0;
  const auto r = std::from_chars(line.data(), line.data() + 8, crc, 16);
  if (r.ec != std::errc{} || r.ptr != line.data() + 8) {
    return false;
  }
  const std::string_view body = line.substr(9);
  if (crc32(body) != crc) {
    return false;
  }
  const auto parts = split(body);
  JournalRecord rec;
  if (parts[0] == "cursor" && parts.size() == 4) {
    rec.kind = JournalRecord::Kind::cursor;
    if (!unescape(parts[1], rec.robot_id) || !parse_u64(parts[2], rec.cursor.session) ||
        !parse_u64(parts[3], rec.cursor.seq)) {
      return false;
    }
  } else if (parts[0] == "grant" && parts.size() == 3) {
    rec.kind = JournalRecord::Kind::grant;
    if (!unescape(parts[1], rec.region_id) || !unescape(parts[2], rec.robot_id)) {
      return false;
    }
  } else if (parts[0] == "free" && parts.size() == 2) {
    rec.kind = JournalRecord::Kind::free;
    if (!unescape(parts[1], rec.region_id)) {
      return false;
    }
  } else {
    return false;
  }
  out = std::move(rec);
  return true;
}

void ArbiterJournal::apply(const JournalRecord& r, ArbiterSnapshot& s) {
  switch (r.kind) {
    case JournalRecord::Kind::cursor:
      s.cursors[r.robot_id] = r.cursor;
      break;
    case JournalRecord::Kind::grant:
      s.holders[r.region_id] = r.robot_id;
      break;
    case JournalRecord::Kind::free:
      s.holders.erase(r.region_id);
      break;
  }
}

core::Result<JournalReplay> ArbiterJournal::open() {
  auto data = storage_->read_all();
  if (!data) {
    return data.error();
  }
  JournalReplay replay;
  const std::string& text = *data;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      replay.problem = "torn record at byte " + std::to_string(pos) + " (no newline)";
      break;
    }
    JournalRecord rec;
    if (!decode(std::string_view(text).substr(pos, nl - pos), rec)) {
      replay.problem = "corrupt record at byte " + std::to_string(pos);
      break;
    }
    apply(rec, replay.snapshot);
    ++replay.records;
    pos = nl + 1;
  }
  replay.dropped_bytes = text.size() - pos;
  if (replay.dropped_bytes > 0) {
    if (auto s = storage_->truncate(pos); !s) {
      return s.error();
    }
  }
  snapshot_ = replay.snapshot;
  if (auto s = compact(); !s) {
    return s.error();
  }
  return replay;
}

core::Status ArbiterJournal::compact() {
  std::string all;
  for (const auto& [robot, cursor] : snapshot_.cursors) {
    JournalRecord r;
    r.kind = JournalRecord::Kind::cursor;
    r.robot_id = robot;
    r.cursor = cursor;
    all += encode(r);
  }
  for (const auto& [region, robot] : snapshot_.holders) {
    JournalRecord r;
    r.kind = JournalRecord::Kind::grant;
    r.region_id = region;
    r.robot_id = robot;
    all += encode(r);
  }
  since_compaction_ = 0;
  return storage_->replace(all);
}

core::Status ArbiterJournal::commit(const std::vector<JournalRecord>& records) {
  if (records.empty()) {
    return {};
  }
  std::string bytes;
  for (const auto& r : records) {
    bytes += encode(r);
  }
  if (auto s = storage_->append(bytes); !s) {
    return s;
  }
  for (const auto& r : records) {
    apply(r, snapshot_);
  }
  since_compaction_ += records.size();
  if (since_compaction_ >= compact_every_) {
    return compact();
  }
  return {};
}

}  // namespace amr::traffic
