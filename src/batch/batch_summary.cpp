// Batch summary rows (keypose/batch.h): from an extraction, from a result written earlier, and
// the summary files.

#include <fmt/format.h>

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "keypose/batch.h"
#include "keypose/name_text.h"

namespace keypose {

namespace {

using Json = nlohmann::ordered_json;

template <typename T>
std::optional<T> get(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return std::nullopt;
  try {
    return j[key].get<T>();
  } catch (const Json::exception&) {
    return std::nullopt;
  }
}

// A text field of the CSV: names and messages hold bytes of file and joint names, written as
// UTF-8 text by the name rule (name_text), then quoted where needed.
std::string csv_field(const std::string& bytes) {
  std::string s = name_text(bytes);
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

template <typename T>
std::string csv_number(const std::optional<T>& v) {
  return v ? fmt::format("{}", *v) : std::string();
}

template <typename T>
Json json_or_null(const std::optional<T>& v) {
  return v ? Json(*v) : Json(nullptr);
}

Json row_json(const BatchRow& r) {
  Json e;
  e["file"] = name_text(r.file);
  e["result"] = name_text(r.result);
  e["status"] = r.status;
  e["frames"] = json_or_null(r.frames);
  e["keys"] = json_or_null(r.keys);
  e["ratio_pct"] = json_or_null(r.ratio_pct);
  e["paper_E"] = json_or_null(r.paper_E);
  e["position_mean_cm"] = json_or_null(r.position_mean_cm);
  e["position_max_cm"] = json_or_null(r.position_max_cm);
  e["slide_cm_per_s"] = json_or_null(r.slide_cm_per_s);
  e["max_contact_error_cm"] = json_or_null(r.max_contact_error_cm);
  e["time_ms"] = json_or_null(r.time_ms);
  e["error"] = r.error.empty() ? Json(nullptr) : Json(name_text(r.error));
  return e;
}

}  // namespace

BatchRow batch_row(const Extraction& ex, std::string result, double time_ms) {
  BatchRow row;
  row.file = ex.source_file;
  row.result = std::move(result);
  row.status = "ok";
  row.frames = ex.analysed.frames;
  row.keys = ex.selection.keys.size();
  row.ratio_pct = ex.compression_ratio_pct();
  row.paper_E = ex.paper_E;
  if (ex.position) {
    row.position_mean_cm = ex.position->mean_cm;
    row.position_max_cm = ex.position->max_cm;
  }
  if (ex.foot_slide) {
    row.slide_cm_per_s = ex.foot_slide->reconstruction_cm_per_s;
    row.max_contact_error_cm = ex.foot_slide->max_contact_error_cm;
  }
  row.time_ms = time_ms;
  return row;
}

BatchRow batch_error_row(std::string file, std::string result, std::string message,
                         std::optional<double> time_ms) {
  BatchRow row;
  row.file = std::move(file);
  row.result = std::move(result);
  row.status = "error";
  row.error = std::move(message);
  row.time_ms = time_ms;
  return row;
}

std::string batch_row_json(const BatchRow& row) { return row_json(row).dump(); }

std::optional<BatchRow> batch_row_from_result(std::string_view json_text) {
  const Json j = Json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains("file") || !j.contains("key_count"))
    return std::nullopt;
  BatchRow row;
  row.file = get<std::string>(j, "file").value_or("");
  row.frames = get<std::size_t>(j, "frames");
  row.keys = get<std::size_t>(j, "key_count");
  row.ratio_pct = get<double>(j, "compression_ratio_pct");
  if (j.contains("error")) {
    row.paper_E = get<double>(j["error"], "paper_E");
    row.position_mean_cm = get<double>(j["error"], "position_mean_cm");
    row.position_max_cm = get<double>(j["error"], "position_max_cm");
    const Json& e = j["error"];
    if (e.contains("foot_slide") && e["foot_slide"].is_object()) {
      row.slide_cm_per_s = get<double>(e["foot_slide"], "reconstruction_cm_per_s");
      row.max_contact_error_cm = get<double>(e["foot_slide"], "max_contact_error_cm");
    }
  }
  row.time_ms = get<double>(j, "batch_time_ms");
  return row;
}

std::string batch_summary_csv(std::span<const BatchRow> rows) {
  std::string s =
      "file,result,status,frames,keys,ratio_pct,paper_E,position_mean_cm,position_max_cm,slide_cm_per_s,"
      "max_contact_error_cm,time_ms,error\n";
  for (const BatchRow& r : rows) {
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(r.file), csv_field(r.result),
                     r.status, csv_number(r.frames), csv_number(r.keys), csv_number(r.ratio_pct),
                     csv_number(r.paper_E), csv_number(r.position_mean_cm), csv_number(r.position_max_cm),
                     csv_number(r.slide_cm_per_s), csv_number(r.max_contact_error_cm), csv_number(r.time_ms),
                     csv_field(r.error));
  }
  return s;
}

std::string batch_summary_json(std::span<const BatchRow> rows) {
  Json j;
  std::map<std::string, std::size_t> counts{{"ok", 0}, {"skipped", 0}, {"error", 0}};
  Json list = Json::array();
  for (const BatchRow& r : rows) {
    ++counts[r.status];
    list.push_back(row_json(r));
  }
  j["files"] = rows.size();
  j["ok"] = counts["ok"];
  j["skipped"] = counts["skipped"];
  j["failed"] = counts["error"];
  j["results"] = std::move(list);
  return j.dump(2) + "\n";
}

}  // namespace keypose
