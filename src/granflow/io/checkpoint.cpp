#include "granflow/io/checkpoint.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include "granflow/core/error.hpp"
#include "granflow/core/version.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/digest.hpp"

// File layout (all little-endian):
//   "GRANFLOWCKPT"                12 bytes
//   format version                uint32           } this prefix never changes, so any
//   granflow version              uint64 n + bytes } future format can name its writer
//   tag "info", method, case_digest (strings), time (double), step (int64)
//   tag "state", state byte count (uint64), the Simulation's save_state bytes
//   tag "extra", extra byte count (uint64), the extra state's bytes (format >= 2)
//   tag "end"
//   FNV-1a 64 of every byte before it (uint64)
namespace granflow {
namespace {

static_assert(std::endian::native == std::endian::little,
              "checkpoints are written as little-endian memory images");

constexpr char kMagic[] = "GRANFLOWCKPT";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
constexpr std::uint32_t kFormat = kCheckpointFormat;

template <class T>
bool peek(const std::string& bytes, std::size_t offset, T& v) {
  if (bytes.size() < offset + sizeof(T)) return false;
  std::memcpy(&v, bytes.data() + offset, sizeof(T));
  return true;
}

// The never-changing prefix: format version and the writer's granflow version, if readable.
struct Prefix {
  std::uint32_t format = 0;
  std::string version = "?";
};

Prefix read_prefix(const std::string& bytes) {
  Prefix p;
  peek(bytes, kMagicSize, p.format);
  std::uint64_t n = 0;
  const std::size_t at = kMagicSize + sizeof(std::uint32_t);
  if (peek(bytes, at, n) && n < 256 && bytes.size() >= at + sizeof n + n)
    p.version = bytes.substr(at + sizeof n, n);
  return p;
}

// A section: tag, byte count, the bytes `save` writes (none without it). The count is written
// as a placeholder and set once the bytes are out, so the section streams to the file; in a
// stream that cannot seek (a rank that writes no file) it stays the placeholder.
void put_section(std::ostream& out, BinaryWriter& w, const char* tag, const SaveExtra& save) {
  w.tag(tag);
  const std::streamoff at = out.tellp();
  w.put<std::uint64_t>(0);
  if (save) save(w);
  const std::streamoff end = out.tellp();
  if (at < 0 || end < 0) return;
  out.seekp(at);
  w.put<std::uint64_t>(static_cast<std::uint64_t>(end - at) - sizeof(std::uint64_t));
  out.seekp(end);
}

// Appends the FNV-1a 64 of every byte of the file open as `fd`, read back in chunks.
void append_checksum(int fd, const std::filesystem::path& path) {
  std::uint64_t sum = fnv1a64({});
  std::vector<char> chunk(std::size_t{1} << 20);
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(fd, chunk.data(), chunk.size(), at);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw RunError("cannot write " + path.string() + ": read back failed");
    if (n == 0) break;
    sum = fnv1a64(std::string_view(chunk.data(), static_cast<std::size_t>(n)), sum);
    at += n;
  }
  if (::lseek(fd, 0, SEEK_END) < 0)
    throw RunError("cannot write " + path.string() + ": seek failed");
  write_all(fd, std::string_view(reinterpret_cast<const char*>(&sum), sizeof sum), path);
}

// Reads a section written by put_section through `load`, or skips it without one. A load that
// reads another number of bytes than were written means `what` changed its layout.
void read_section(std::istream& in, BinaryReader& r, const char* tag, const LoadExtra& load,
                  const std::string& what, const std::string& differs) {
  r.expect_tag(tag);
  const auto size = r.get<std::uint64_t>();
  const auto begin = static_cast<std::uint64_t>(in.tellg());
  if (!load) {
    in.seekg(static_cast<std::streamoff>(begin + size));
    return;
  }
  load(r);
  const auto read = static_cast<std::uint64_t>(in.tellg()) - begin;
  if (!in || read != size)
    throw RunError(fmt::format("{} holds {} bytes but {} were read: {} from the one that wrote it",
                               what, size, read, differs));
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const Simulation& sim,
                      const CheckpointInfo& info, const SaveExtra& save_extra) {
  // Streamed to the file: a checkpoint of the whole system is never held in memory beside the
  // state it is written from.
  write_file_atomic_streamed(
      path,
      [&](std::ostream& out) {
        out.write(kMagic, kMagicSize);
        BinaryWriter w(out);
        w.put(kFormat);
        w.put(std::string(kVersion));
        w.tag("info");
        w.put(info.method);
        w.put(info.case_digest);
        w.put(info.time);
        w.put(info.step);
        put_section(out, w, "state", [&](BinaryWriter& s) { sim.save_state(s); });
        put_section(out, w, "extra", save_extra);
        w.tag("end");
        if (!out) throw RunError("cannot serialise the state for checkpoint " + path.string());
      },
      [&](int fd) { append_checksum(fd, path); });
}

namespace {

// The file opened and placed after its magic, refused unless magic, format and checksum are
// right. The checksum is taken over the file in chunks and the state is then read from the
// file itself: a checkpoint of the whole system is never held in memory beside the state it
// loads.
std::ifstream verified_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw RunError("cannot open checkpoint " + name);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  // The magic and the never-changing prefix (a writer's version has fewer than 256 bytes).
  constexpr std::uint64_t kHead = kMagicSize + sizeof(std::uint32_t) + sizeof(std::uint64_t) + 256;
  std::string head(std::min(size, kHead), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (!in) throw RunError("cannot read checkpoint " + name);
  if (head.size() < kMagicSize || head.compare(0, kMagicSize, kMagic) != 0)
    throw RunError("checkpoint " + name + " is not a granflow checkpoint (no GRANFLOWCKPT magic)");
  // A different format is named as such even if its checksum differs from ours: later formats
  // may check differently. Within our format a bad checksum means damage or truncation.
  const Prefix prefix = read_prefix(head);
  if (prefix.format != kFormat)
    throw RunError(fmt::format(
        "checkpoint {} was written by granflow {} with format {}; this is granflow {} with "
        "format {} and cannot read it: rerun from the start with this version",
        name, prefix.version, prefix.format, kVersion, kFormat));
  std::uint64_t stored_sum = 0;
  bool intact = size >= kMagicSize + sizeof(std::uint32_t) + sizeof stored_sum;
  if (intact) {
    in.seekg(0);
    std::uint64_t sum = fnv1a64({});
    std::vector<char> chunk(std::size_t{1} << 20);
    for (std::uint64_t left = size - sizeof stored_sum; left > 0;) {
      const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(left, chunk.size()));
      in.read(chunk.data(), static_cast<std::streamsize>(n));
      if (!in) throw RunError("cannot read checkpoint " + name);
      sum = fnv1a64(std::string_view(chunk.data(), n), sum);
      left -= n;
    }
    in.read(reinterpret_cast<char*>(&stored_sum), sizeof stored_sum);
    intact = in && stored_sum == sum;
  }
  if (!intact)
    throw RunError(fmt::format(
        "checkpoint {} is damaged or truncated ({} bytes, checksum mismatch): it was not loaded",
        name, size));
  in.seekg(static_cast<std::streamoff>(kMagicSize));
  return in;
}

// Reads the header after the magic: format, writer version and the info section.
CheckpointHeader read_header(BinaryReader& r, const std::string& name) {
  CheckpointHeader header;
  CheckpointInfo& info = header.info;
  try {
    r.get<std::uint32_t>();
    r.get(header.granflow_version);
    r.expect_tag("info");
    r.get(info.method);
    r.get(info.case_digest);
    r.get(info.time);
    r.get(info.step);
  } catch (const RunError& e) {
    throw RunError("checkpoint " + name + ": " + e.what());
  }
  return header;
}

}  // namespace

CheckpointHeader read_checkpoint_header(const std::filesystem::path& path) {
  std::ifstream in = verified_file(path);
  BinaryReader r(in);
  return read_header(r, path.string());
}

CheckpointInfo read_checkpoint(const std::filesystem::path& path, Simulation& sim,
                               const CheckpointInfo& expected, const LoadExtra& load_extra) {
  const std::string name = path.string();
  // The processes of a distributed run: the first checks the file and reads it from disk for
  // all of them (SharedFileReading), each loading its own share of what it reads.
  std::ifstream plain;
  std::unique_ptr<std::istream> shared;
  if (const SharedFileReading* reading = sim.shared_reading()) {
    reading->check_once([&] { verified_file(path); });
    shared = reading->open(path, static_cast<std::streamoff>(kMagicSize));
  } else {
    plain = verified_file(path);
  }
  std::istream& in = shared ? *shared : plain;
  BinaryReader r(in);
  const CheckpointInfo info = read_header(r, name).info;

  // Every process of a distributed run reads the same header: its verdicts are the same on all
  // of them, and stop them with one message.
  const auto refuse = [&](const std::string& why) {
    if (shared) throw CollectiveRunError(why);
    throw RunError(why);
  };
  if (info.method != expected.method)
    refuse(fmt::format("checkpoint {} holds a '{}' run; this run uses method '{}'", name,
                       info.method, expected.method));
  if (info.case_digest != expected.case_digest)
    refuse(fmt::format(
        "checkpoint {} was written for a different case (case digest {}; this case has {}): "
        "restart with the run folder's own case.toml and no changed settings",
        name, info.case_digest, expected.case_digest));

  try {
    read_section(
        in, r, "state", [&](BinaryReader& rd) { sim.load_state(rd); },
        fmt::format("the {} state", info.method), "the method's state layout differs");
    read_section(in, r, "extra", load_extra, "the run's measures state", "its layout differs");
    r.expect_tag("end");
  } catch (const RunError& e) {
    throw RunError("checkpoint " + name + ": " + e.what());
  }
  if (sim.step_index() != info.step)
    throw RunError(
        fmt::format("checkpoint {}: header says step {} but the loaded state is at step {}", name,
                    info.step, sim.step_index()));
  return info;
}

}  // namespace granflow
