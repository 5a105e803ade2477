// BVH writer: the layout of the cgspeed files (tabs, "End Site", one frame per line), LF endings.

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <vector>

#include "keypose/bvh.h"
#include "keypose/io.h"

namespace keypose {
namespace {

void write_indent(std::string& out, std::size_t depth) { out.append(depth, '\t'); }

// One number: fixed with `decimals` digits after the point, or, at kBvhExactDecimals, the
// shortest text that reads back to the same double (fixed 17 digits would still round values
// below 0.1, whose significant digits start later).
void write_number(std::string& out, double v, int decimals) {
  if (decimals >= kBvhExactDecimals) {
    fmt::format_to(std::back_inserter(out), "{}", v);
  } else {
    fmt::format_to(std::back_inserter(out), "{:.{}f}", v, decimals);
  }
}

void write_vec(std::string& out, const Vec3& v, int decimals) {
  write_number(out, v.x, decimals);
  out += ' ';
  write_number(out, v.y, decimals);
  out += ' ';
  write_number(out, v.z, decimals);
}

}  // namespace

Result<std::string> format_bvh(const Motion& motion, const BvhWriteOptions& options) {
  // A parent past its child would index children[] out of range, a joint's channels past the
  // frame would read past the row: refused before any text is made.
  if (auto ok = check_motion(motion, "motion"); !ok) return std::unexpected(ok.error());
  const int decimals = std::clamp(options.decimals, 0, kBvhExactDecimals);
  const auto& joints = motion.skeleton.joints;
  std::string out = "HIERARCHY\n";

  // Children lists, so the depth-first text can be emitted without recursion.
  std::vector<std::vector<std::size_t>> children(joints.size());
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent < 0) {
      roots.push_back(i);
    } else {
      children[static_cast<std::size_t>(joints[i].parent)].push_back(i);
    }
  }
  // Stack entries: joint index and whether its body has been opened already.
  struct Item {
    std::size_t joint;
    bool close;
  };
  std::vector<Item> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, false});
  std::vector<std::size_t> depth(joints.size(), 0);
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const Joint& j = joints[item.joint];
    const std::size_t d = depth[item.joint];
    if (item.close) {
      for (const Vec3& site : j.end_sites) {
        write_indent(out, d + 1);
        out += "End Site\n";
        write_indent(out, d + 1);
        out += "{\n";
        write_indent(out, d + 2);
        out += "OFFSET ";
        write_vec(out, site, decimals);
        out += '\n';
        write_indent(out, d + 1);
        out += "}\n";
      }
      write_indent(out, d);
      out += "}\n";
      continue;
    }
    write_indent(out, d);
    out += j.parent < 0 ? "ROOT " : "JOINT ";
    out += j.name;
    out += '\n';
    write_indent(out, d);
    out += "{\n";
    write_indent(out, d + 1);
    out += "OFFSET ";
    write_vec(out, j.offset, decimals);
    out += '\n';
    write_indent(out, d + 1);
    fmt::format_to(std::back_inserter(out), "CHANNELS {}", j.channels.size());
    for (ChannelType c : j.channels) {
      out += ' ';
      out += channel_name(c);
    }
    out += '\n';
    stack.push_back({item.joint, true});
    const auto& kids = children[item.joint];
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) {
      depth[*it] = d + 1;
      stack.push_back({*it, false});
    }
  }

  out += "MOTION\n";
  fmt::format_to(std::back_inserter(out), "Frames: {}\nFrame Time: {}\n", motion.frames, motion.frame_time);
  // Values are written in the channel order of the joints as listed; the reader assigns
  // columns in text order, which for a depth-first write is joint order.
  std::vector<std::size_t> columns;
  for (const Joint& j : joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c) columns.push_back(j.first_channel + c);
  }
  for (std::size_t f = 0; f < motion.frames; ++f) {
    const auto row = motion.frame(f);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c > 0) out += ' ';
      write_number(out, row[columns[c]], decimals);
    }
    out += '\n';
  }
  return out;
}

Result<void> write_bvh(const Motion& motion, const std::filesystem::path& path,
                       const BvhWriteOptions& options) {
  auto text = format_bvh(motion, options);
  if (!text) return std::unexpected(text.error());
  return write_file_atomic(path, *text);
}

}  // namespace keypose
