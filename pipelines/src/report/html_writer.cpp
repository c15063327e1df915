// report.html: the page. Reads report.json's sections, grades the checks against
// ReportThresholds, and lays out the summary, the per-label table (worst first, sortable by a
// few lines of inline JS), the pictures (PNG data: URIs from io::encode_png, inline SVG) and
// the details. Everything is inline so the file opens anywhere without network access.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/pipelines/report_html.h"
#include "report_parts.h"

namespace labelmesh::pipelines {
namespace {

using json = nlohmann::json;
using namespace report;

// ---------- small helpers ----------

std::string fmt(double v, const char* f = "%.3g") {
  if (!std::isfinite(v)) return "&#8212;";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  std::string s = buf;
  // "-0.00": a tiny negative value printed as zero reads as a sign error; show it unsigned.
  if (s[0] == '-' && s.find_first_not_of("0.", 1) == std::string::npos) s = (std::string(f).find('+') != std::string::npos ? "+" : "") + s.substr(1);
  return s;
}
std::string fmt_int(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  std::string s = buf, out;
  // Thin-space thousands separators for readability, as the UTF-8 character rather than an HTML
  // entity: notes are escaped as text, which showed the entity literally ("2&#8201;328").
  int lead = static_cast<int>(s.size()) - (s[0] == '-' ? 1 : 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '-') continue;
    --lead;
    if (lead > 0 && lead % 3 == 0) out += "\xE2\x80\x89";  // U+2009 THIN SPACE: plain text, safe to escape
  }
  return out;
}

std::optional<double> number(const json& j, const char* key) {
  if (!j.is_object()) return std::nullopt;
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}
const json* object(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it != j.end() && it->is_object() ? &*it : nullptr;
}
const json* array(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it != j.end() && it->is_array() ? &*it : nullptr;
}
// Entries of an array of {"label": L, ...} by label.
std::map<Label, const json*> by_label(const json* arr) {
  std::map<Label, const json*> m;
  if (!arr) return m;
  for (const json& e : *arr) {
    if (e.is_object() && e.contains("label") && e["label"].is_number_integer()) m[e["label"].get<Label>()] = &e;
  }
  return m;
}

enum class Verdict { kFail = 0, kWarn = 1, kPass = 2, kNone = 3 };
const char* verdict_class(Verdict v) {
  switch (v) {
    case Verdict::kFail: return "fail";
    case Verdict::kWarn: return "warn";
    case Verdict::kPass: return "pass";
    case Verdict::kNone: return "none";
  }
  return "none";
}
const char* verdict_text(Verdict v) {
  switch (v) {
    case Verdict::kFail: return "fail";
    case Verdict::kWarn: return "warn";
    case Verdict::kPass: return "pass";
    case Verdict::kNone: return "not computed";
  }
  return "not computed";
}
Verdict worse(Verdict a, Verdict b) {
  if (a == Verdict::kNone) return b;
  if (b == Verdict::kNone) return a;
  return static_cast<int>(a) < static_cast<int>(b) ? a : b;
}
// Higher is better: pass at >= pass, warn at >= warn.
Verdict grade_high(double x, double pass, double warn) {
  return x >= pass ? Verdict::kPass : x >= warn ? Verdict::kWarn : Verdict::kFail;
}
// Lower is better: pass at <= pass, warn at <= warn.
Verdict grade_low(double x, double pass, double warn) {
  return x <= pass ? Verdict::kPass : x <= warn ? Verdict::kWarn : Verdict::kFail;
}
std::string badge(Verdict v) {
  return std::string("<span class=\"badge ") + verdict_class(v) + "\">" + verdict_text(v) + "</span>";
}

struct Check {
  std::string name;
  Verdict verdict = Verdict::kNone;
  std::string value;      // HTML
  std::string threshold;  // HTML
  std::string source;     // HTML
};

struct Row {
  Label label = 0;
  std::string name;
  Rgb color{};
  std::int64_t voxels = 0;
  double volume_mm3 = 0;
  std::optional<double> dice, vol_diff, hd95_mm, hd95_vox, mean_mm, max_mm, min_dihedral;
  std::optional<double> in_components, out_components, lost, tets;
  std::optional<double> edge_median, edge_target;  // tet edges (quality section); the sizing's target
  bool missing = false;
  Verdict verdict = Verdict::kNone;
  std::vector<std::string> problems;
};

// A <td> with a sort key; `html` shown, `key` sorted on (empty sorts last).
std::string td(const std::string& html, const std::string& key, const std::string& cls = "num") {
  return "<td class=\"" + cls + "\" data-v=\"" + key + "\">" + html + "</td>";
}
std::string td_opt(const std::optional<double>& v, const char* f = "%.3g", Verdict grade = Verdict::kNone) {
  if (!v) return "<td class=\"num na\" data-v=\"\">&#8212;</td>";
  char key[64];
  std::snprintf(key, sizeof key, "%.17g", *v);
  std::string cls = "num";
  if (grade == Verdict::kFail || grade == Verdict::kWarn) cls += std::string(" cell-") + verdict_class(grade);
  return td(fmt(*v, f), key, cls);
}

std::string base64(const std::string& in) {
  // Written by hand: a dozen lines; no base64 library is among the project's dependencies.
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

const char* kStyle = R"CSS(
:root{--fg:#1d232b;--muted:#5f6b7a;--line:#dfe3e8;--bg:#ffffff;--soft:#f4f6f8;
--pass:#1f7a3f;--pass-bg:#e3f4e8;--warn:#8a5a00;--warn-bg:#fff1cc;--fail:#b3261e;--fail-bg:#fde2e0;--none:#5f6b7a;--none-bg:#eceff2}
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,sans-serif;color:var(--fg);background:var(--bg)}
main{max-width:1200px;margin:0 auto;padding:24px 28px 60px}
h1{font-size:22px;margin:0 0 2px;font-weight:650}
h2{font-size:17px;margin:34px 0 10px;padding-bottom:4px;border-bottom:1px solid var(--line);font-weight:650}
h3{font-size:14px;margin:16px 0 6px;font-weight:650}
.sub{color:var(--muted);margin:0 0 16px;word-break:break-all}
.banner{display:flex;align-items:center;gap:14px;padding:12px 16px;border-radius:8px;margin:8px 0 14px;font-size:15px}
.banner.pass{background:var(--pass-bg);color:var(--pass)}.banner.warn{background:var(--warn-bg);color:var(--warn)}
.banner.fail{background:var(--fail-bg);color:var(--fail)}.banner.none{background:var(--none-bg);color:var(--none)}
.banner b{font-size:20px;letter-spacing:.04em;text-transform:uppercase}
table{border-collapse:collapse;width:100%;margin:6px 0 8px;font-variant-numeric:tabular-nums}
th,td{padding:5px 8px;border-bottom:1px solid var(--line);text-align:left;vertical-align:top}
th{background:var(--soft);font-weight:600;font-size:12.5px;color:#333d48;white-space:nowrap}
table.sortable th{cursor:pointer;user-select:none}
table.sortable th:hover{background:#e8ecf0}
th.asc::after{content:" \25B2";font-size:9px}th.desc::after{content:" \25BC";font-size:9px}
td.num{text-align:right;white-space:nowrap}td.na{color:#a0a8b2}
td.cell-fail{background:var(--fail-bg);color:var(--fail);font-weight:600}
td.cell-warn{background:var(--warn-bg);color:var(--warn);font-weight:600}
.badge{display:inline-block;min-width:44px;text-align:center;padding:1px 8px;border-radius:10px;font-size:12px;font-weight:650}
.badge.pass{background:var(--pass-bg);color:var(--pass)}.badge.warn{background:var(--warn-bg);color:var(--warn)}
.badge.fail{background:var(--fail-bg);color:var(--fail)}.badge.none{background:var(--none-bg);color:var(--none);font-weight:500}
.sw{display:inline-block;width:14px;height:14px;border-radius:3px;vertical-align:-2px;margin-right:6px;border:1px solid rgba(0,0,0,.25)}
.legend{display:flex;flex-wrap:wrap;gap:6px 16px;margin:6px 0 10px;font-size:12.5px}
.legend .sw{width:22px;height:22px;vertical-align:-6px}
.gallery{display:flex;flex-wrap:wrap;gap:16px;align-items:flex-start}
figure{margin:0}figcaption{font-size:12px;color:var(--muted);margin-top:4px;max-width:420px}
.slice{position:relative;display:inline-block;line-height:0;padding:13px;background:#202026;border-radius:6px}
.slice img{image-rendering:pixelated;display:block}
.ol{position:absolute;color:#e6e6e6;font:600 11px/1 system-ui,sans-serif}
.ol.l{left:3px;top:50%}.ol.r{right:3px;top:50%}.ol.t{top:2px;left:50%}.ol.b{bottom:2px;left:50%}
.view img{border:1px solid var(--line);border-radius:6px;display:block}
.charts{display:grid;grid-template-columns:repeat(auto-fit,minmax(420px,1fr));gap:18px}
svg.chart{width:100%;height:auto;background:#fff;border:1px solid var(--line);border-radius:6px}
svg .grid{stroke:#eceff2;stroke-width:1}svg .axis{stroke:#8a949f;stroke-width:1}
svg .tick{font:10px system-ui,sans-serif;fill:#5f6b7a}svg .label{font:11px system-ui,sans-serif;fill:#333d48}
svg .bar{fill:#4a78b5}svg .bar.low{fill:#d9534f}svg .dot{stroke:#1d232b;stroke-width:1}
svg .band-pass{fill:#e3f4e8}svg .band-warn{fill:#fff6dc}
.note{background:var(--soft);border-left:3px solid #a0a8b2;padding:6px 10px;margin:8px 0;color:#39424d;font-size:13px}
.small{font-size:12px;color:var(--muted)}
details summary{cursor:pointer;color:#2d5d9a;margin:8px 0}
.scroll{overflow-x:auto}table.narrow{width:auto;min-width:360px}
table.labels{font-size:12.5px}table.labels td{white-space:nowrap}table.labels td.small{white-space:normal;min-width:160px}
table.labels th{font-size:11.5px;padding:5px 6px;white-space:normal;vertical-align:bottom}table.labels td{padding:4px 6px}
code{font-family:ui-monospace,SFMono-Regular,Menlo,Consolas,monospace;font-size:12.5px}
)CSS";

const char* kScript = R"JS(
(function(){
  function key(td){var v=td.getAttribute('data-v');if(v===null)v=td.textContent;return v;}
  document.querySelectorAll('table.sortable').forEach(function(table){
    table.querySelectorAll('th').forEach(function(th){
      th.addEventListener('click',function(){
        var col=th.cellIndex,body=table.tBodies[0],rows=Array.prototype.slice.call(body.rows);
        var asc=!th.classList.contains('asc');
        table.querySelectorAll('th').forEach(function(h){h.classList.remove('asc','desc');});
        th.classList.add(asc?'asc':'desc');
        rows.sort(function(a,b){
          var x=key(a.cells[col]),y=key(b.cells[col]);
          if(x===''&&y==='')return 0;if(x==='')return 1;if(y==='')return -1;
          var nx=parseFloat(x),ny=parseFloat(y),c;
          if(!isNaN(nx)&&!isNaN(ny)&&String(nx)!=='NaN')c=nx-ny;else c=x.localeCompare(y);
          return asc?c:-c;
        });
        rows.forEach(function(r){body.appendChild(r);});
      });
    });
  });
})();
)JS";

std::string img_tag(const io::RgbImage& image, const std::string& alt, const std::string& extra = "") {
  const std::string uri = png_data_uri(image);
  if (uri.empty()) return "<div class=\"note\">" + html_escape(alt) + ": the PNG could not be encoded.</div>";
  return "<img src=\"" + uri + "\" width=\"" + std::to_string(image.width) + "\" height=\"" +
         std::to_string(image.height) + "\" alt=\"" + html_escape(alt) + "\"" + extra + ">";
}

std::string slice_figure(const SlicePicture& pic, const std::string& caption) {
  std::string s = "<figure><div class=\"slice\">";
  s += img_tag(pic.image, pic.plane + " slice");
  s += std::string("<span class=\"ol l\">") + pic.letters[0] + "</span><span class=\"ol r\">" + pic.letters[1] +
       "</span><span class=\"ol t\">" + pic.letters[2] + "</span><span class=\"ol b\">" + pic.letters[3] + "</span>";
  s += "</div><figcaption>" + caption + "</figcaption></figure>";
  return s;
}

}  // namespace

namespace report {

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string png_data_uri(const io::RgbImage& image) {
  auto png = io::encode_png(image);
  if (!png.ok()) return {};
  return "data:image/png;base64," + base64(*png);
}

}  // namespace report

StatusOr<std::string> render_report_html(const std::string& report_json, const LabelVolume& volume,
                                         const SurfaceMesh& surface, const TetMesh& tets,
                                         const LabelTable& table, const ReportHtmlOptions& options) {
  json rep = json::parse(report_json, nullptr, false);
  if (rep.is_discarded() || !rep.is_object()) return InvalidInput("report.json: not a JSON object");
  const ReportThresholds& th = options.thresholds;
  const json empty = json::object();
  const json& input = object(rep, "input") ? rep["input"] : empty;
  const json& surf = object(rep, "surface") ? rep["surface"] : empty;
  const json& tetj = object(rep, "tets") ? rep["tets"] : empty;
  const json* agreement = object(rep, "agreement");
  const json* quality = object(rep, "quality");
  std::vector<std::string> notes;

  // ---------- per-label rows ----------
  const VolumeExtents extents = volume_extents(volume);
  const auto input_labels = by_label(array(input, "labels"));
  const auto agree_labels = agreement ? by_label(array(*agreement, "per_label")) : std::map<Label, const json*>{};
  const auto quality_labels = quality ? by_label(array(*quality, "per_label")) : std::map<Label, const json*>{};
  const auto tet_labels = by_label(array(tetj, "per_label"));
  const json* simplification = object(rep, "simplification");
  const json* sizing = simplification ? object(*simplification, "sizing") : nullptr;
  const auto sizing_labels = sizing ? by_label(array(*sizing, "per_label")) : std::map<Label, const json*>{};
  const auto surf_volumes = by_label(array(surf, "volume_per_label"));
  const auto surface_label_list = core::surface_labels(surface);
  const std::set<Label> in_surface(surface_label_list.begin(), surface_label_list.end());
  std::set<Label> in_tets(tets.labels.begin(), tets.labels.end());
  std::set<Label> agreement_missing;
  if (agreement) {
    if (const json* sm = object(*agreement, "summary"); sm && sm->contains("labels_missing") && (*sm)["labels_missing"].is_array()) {
      for (const json& l : (*sm)["labels_missing"]) {
        if (l.is_number_integer()) agreement_missing.insert(l.get<Label>());
      }
    }
  }
  // Without a "quality" section the dihedral angles come from the tets (one pass).
  std::vector<std::pair<Label, double>> computed_min_dihedral;
  const bool quality_histogram = quality && array(*quality, "dihedral_bins_deg");
  AngleHistogram computed_dihedral;
  if (!quality_histogram && !tets.tets.empty()) {
    computed_dihedral = dihedral_histogram(tets, default_dihedral_edges(), quality ? nullptr : &computed_min_dihedral);
  }
  std::string vol_diff_source;
  std::vector<Row> rows;
  for (const auto& [l, ext] : extents.per_label) {
    Row r;
    r.label = l;
    r.name = label_name(l, table);
    if (table.find(l) == table.end() || table.at(l).name.empty()) {
      auto it = input_labels.find(l);
      if (it != input_labels.end() && it->second->contains("name") && (*it->second)["name"].is_string()) {
        r.name = (*it->second)["name"].get<std::string>();
      }
    }
    r.color = label_color(l, table);
    r.voxels = ext.voxels;
    r.volume_mm3 = ext.voxels * volume.voxel_volume();
    r.missing = !in_surface.count(l) || (!tets.tets.empty() && !in_tets.count(l)) || agreement_missing.count(l);
    if (auto it = agree_labels.find(l); it != agree_labels.end()) {
      const json& a = *it->second;
      r.dice = number(a, "dice");
      r.vol_diff = number(a, "volume_difference_percent");
      if (const json* d = object(a, "distance_mm")) {
        r.hd95_mm = number(*d, "hd95");
        r.mean_mm = number(*d, "mean");
        r.max_mm = number(*d, "max");
      }
      if (const json* d = object(a, "distance_voxels")) r.hd95_vox = number(*d, "hd95");
      r.in_components = number(a, "input_components");
      r.out_components = number(a, "mesh_components");
      if (const json* lc = array(a, "lost_components")) r.lost = static_cast<double>(lc->size());
      vol_diff_source = "agreement (voxelised mesh vs input)";
    }
    if (!r.vol_diff) {
      if (auto it = tet_labels.find(l); it != tet_labels.end()) {
        const auto v = number(*it->second, "volume_mm3");
        if (v && r.volume_mm3 > 0) r.vol_diff = 100.0 * (*v - r.volume_mm3) / r.volume_mm3;
        if (vol_diff_source.empty()) vol_diff_source = "tet volume vs voxel volume (report.json tets)";
      } else if (auto sit = surf_volumes.find(l); sit != surf_volumes.end()) {
        r.vol_diff = number(*sit->second, "final_change_percent");
        if (vol_diff_source.empty()) vol_diff_source = "enclosed surface volume vs voxel volume (report.json surface)";
      }
    }
    if (auto it = tet_labels.find(l); it != tet_labels.end()) r.tets = number(*it->second, "tets");
    if (auto it = quality_labels.find(l); it != quality_labels.end()) {
      r.min_dihedral = number(*it->second, "min_dihedral_deg");
      if (const json* e = object(*it->second, "edge_length_mm")) r.edge_median = number(*e, "median");
    }
    if (sizing) {
      r.edge_target = number(*sizing, "edge_length_mm");
      if (r.edge_target && !(*r.edge_target > 0)) r.edge_target.reset();
      if (auto it = sizing_labels.find(l); it != sizing_labels.end()) r.edge_target = number(*it->second, "edge_length_mm");
    }
    for (const auto& [ml, d] : computed_min_dihedral) {
      if (ml == l) r.min_dihedral = d;
    }
    // Grade.
    auto note = [&](Verdict v, const std::string& what) {
      r.verdict = worse(r.verdict, v);
      if (v == Verdict::kFail || v == Verdict::kWarn) r.problems.push_back(what);
    };
    if (r.missing) note(Verdict::kFail, "missing from the mesh");
    else r.verdict = worse(r.verdict, Verdict::kPass);
    if (r.dice) note(grade_high(*r.dice, th.dice_pass, th.dice_warn), "Dice " + fmt(*r.dice, "%.3f"));
    if (r.vol_diff) note(grade_low(std::abs(*r.vol_diff), th.volume_difference_pass, th.volume_difference_warn),
                         "volume " + fmt(*r.vol_diff, "%+.2f") + "%");
    if (r.hd95_vox) note(grade_low(*r.hd95_vox, th.hd95_voxels_pass, th.hd95_voxels_warn), "HD95 " + fmt(*r.hd95_vox, "%.2f") + " vox");
    if (r.lost) note(*r.lost > 0 ? Verdict::kWarn : Verdict::kPass, fmt_int(*r.lost) + " lost component(s)");
    if (r.min_dihedral) note(grade_high(*r.min_dihedral, th.min_dihedral_pass_deg, th.min_dihedral_warn_deg),
                             "min dihedral " + fmt(*r.min_dihedral, "%.2f") + "&#176;");
    // The sizing reached: a median tet edge more than 30% off its target is worth a look.
    if (r.edge_median && r.edge_target && std::abs(*r.edge_median - *r.edge_target) > 0.3 * *r.edge_target)
      note(Verdict::kWarn, "median edge " + fmt(*r.edge_median, "%.2f") + " mm, target " + fmt(*r.edge_target, "%.2f") + " mm");
    rows.push_back(std::move(r));
  }
  // Worst first: verdict, then Dice ascending, then |volume difference| descending.
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    if (a.verdict != b.verdict) return static_cast<int>(a.verdict) < static_cast<int>(b.verdict);
    const double da = a.dice.value_or(2), db = b.dice.value_or(2);
    if (da != db) return da < db;
    return std::abs(a.vol_diff.value_or(0)) > std::abs(b.vol_diff.value_or(0));
  });
  auto worst_row = [&](auto key) -> const Row* {
    const Row* w = nullptr;
    for (const Row& r : rows) {
      if (key(r) && (!w || *key(r) > *key(*w))) w = &r;
    }
    return w;
  };
  auto label_ref = [](const Row& r) {
    return "<span class=\"sw\" style=\"background:" + css_color(r.color) + "\"></span>" + html_escape(r.name) +
           " (" + std::to_string(r.label) + ")";
  };

  // ---------- angle histograms ----------
  AngleHistogram dihedral, tri_angles;
  std::string dihedral_source, tri_source;
  if (quality_histogram) {
    for (const json& e : (*quality)["dihedral_bins_deg"]) dihedral.edges_deg.push_back(e.get<double>());
    dihedral.counts.assign(dihedral.edges_deg.size() > 1 ? dihedral.edges_deg.size() - 1 : 0, 0.0);
    for (const auto& [l, q] : quality_labels) {
      if (const json* h = array(*q, "dihedral_histogram")) {
        for (std::size_t b = 0; b < h->size() && b < dihedral.counts.size(); ++b) dihedral.counts[b] += (*h)[b].get<double>();
      }
      if (auto m = number(*q, "min_dihedral_deg")) dihedral.min_deg = dihedral.min_deg ? std::min(*dihedral.min_deg, *m) : *m;
    }
    dihedral_source = "report.json quality";
  } else if (!tets.tets.empty()) {
    dihedral = std::move(computed_dihedral);
    dihedral_source = "computed from the tets for this page";
  }
  const json* qsurf = quality ? object(*quality, "surface") : nullptr;
  if (qsurf && array(*qsurf, "triangle_angle_bins_deg") && array(*qsurf, "triangle_angle_histogram")) {
    for (const json& e : (*qsurf)["triangle_angle_bins_deg"]) tri_angles.edges_deg.push_back(e.get<double>());
    for (const json& c : (*qsurf)["triangle_angle_histogram"]) tri_angles.counts.push_back(c.get<double>());
    tri_angles.min_deg = number(*qsurf, "min_triangle_angle_deg");
    tri_source = "report.json quality";
  } else if (!surface.triangles.empty()) {
    tri_angles = triangle_angle_histogram(surface, default_triangle_angle_edges());
    tri_source = "computed from the surface for this page";
  }
  if (!dihedral.min_deg) {
    if (auto m = number(tetj, "min_dihedral_deg")) dihedral.min_deg = m;
  }

  // ---------- checks ----------
  std::vector<Check> checks;
  {
    Check c{"Surface closed (every label's boundary without open edges)"};
    c.threshold = "0 open edges";
    std::optional<double> open;
    if (const json* oe = object(surf, "open_edges")) open = number(*oe, "total");
    if (open) {
      c.source = "report.json surface";
    } else if (!surface.triangles.empty()) {
      double total = 0;
      for (const auto& [l, n] : core::open_edges_per_label(surface)) total += static_cast<double>(n);
      open = total;
      c.source = "computed from the surface";
    }
    if (open) {
      c.verdict = *open == 0 ? Verdict::kPass : Verdict::kFail;
      c.value = fmt_int(*open) + " open edges";
    }
    checks.push_back(c);
  }
  {
    Check c{"Surface free of self-intersections"};
    c.threshold = "0 intersecting triangle pairs, 0 degenerate triangles";
    const auto pairs = number(surf, "self_intersecting_pairs");
    const auto degen = number(surf, "degenerate_triangles");
    if (pairs) {
      c.verdict = (*pairs == 0 && degen.value_or(0) == 0) ? Verdict::kPass : Verdict::kFail;
      c.value = fmt_int(*pairs) + " pairs, " + fmt_int(degen.value_or(0)) + " degenerate";
      c.source = "report.json surface";
    }
    checks.push_back(c);
  }
  {
    Check c{"Every input label present in the mesh"};
    c.threshold = "all " + std::to_string(rows.size()) + " labels";
    std::string missing;
    int n = 0;
    for (const Row& r : rows) {
      if (r.missing) {
        missing += (n++ ? ", " : "") + html_escape(r.name) + " (" + std::to_string(r.label) + ")";
      }
    }
    c.verdict = n == 0 ? Verdict::kPass : Verdict::kFail;
    c.value = n == 0 ? std::to_string(rows.size()) + " of " + std::to_string(rows.size()) : "missing: " + missing;
    c.source = std::string("input voxels vs surface") + (tets.tets.empty() ? "" : " and tets") +
               (agreement ? " and agreement" : "");
    checks.push_back(c);
  }
  {
    Check c{"Dice per label (lowest)"};
    c.threshold = "pass &#8805; " + fmt(th.dice_pass) + ", warn &#8805; " + fmt(th.dice_warn);
    const Row* w = nullptr;
    for (const Row& r : rows) {
      if (r.dice && (!w || *r.dice < *w->dice)) w = &r;
    }
    if (w) {
      c.verdict = grade_high(*w->dice, th.dice_pass, th.dice_warn);
      c.value = fmt(*w->dice, "%.4f") + " &#8212; " + label_ref(*w);
      c.source = "agreement";
      if (agreement->contains("voxelisation") && (*agreement)["voxelisation"].is_string()) {
        c.source += ": " + html_escape((*agreement)["voxelisation"].get<std::string>());
      }
    }
    checks.push_back(c);
  }
  {
    Check c{"Volume difference per label (largest |%|)"};
    c.threshold = "pass &#8804; " + fmt(th.volume_difference_pass) + "%, warn &#8804; " + fmt(th.volume_difference_warn) + "%";
    const Row* w = worst_row([](const Row& r) -> std::optional<double> {
      return r.vol_diff ? std::optional<double>(std::abs(*r.vol_diff)) : std::nullopt;
    });
    if (w) {
      c.verdict = grade_low(std::abs(*w->vol_diff), th.volume_difference_pass, th.volume_difference_warn);
      c.value = fmt(*w->vol_diff, "%+.2f") + "% &#8212; " + label_ref(*w);
      c.source = html_escape(vol_diff_source);
    }
    checks.push_back(c);
  }
  {
    Check c{"Surface distance HD95 per label (largest, voxels)"};
    c.threshold = "pass &#8804; " + fmt(th.hd95_voxels_pass) + " voxel, warn &#8804; " + fmt(th.hd95_voxels_warn) + " voxels";
    const Row* w = worst_row([](const Row& r) { return r.hd95_vox; });
    if (w) {
      c.verdict = grade_low(*w->hd95_vox, th.hd95_voxels_pass, th.hd95_voxels_warn);
      c.value = fmt(*w->hd95_vox, "%.2f") + " vox" + (w->hd95_mm ? " (" + fmt(*w->hd95_mm, "%.2f") + " mm)" : "") +
                " &#8212; " + label_ref(*w);
      c.source = "agreement";
      if (agreement->contains("distance_sampling") && (*agreement)["distance_sampling"].is_string()) {
        c.source += ": " + html_escape((*agreement)["distance_sampling"].get<std::string>());
      }
    }
    checks.push_back(c);
  }
  {
    Check c{"Connected components kept"};
    c.threshold = "0 lost (any lost component warns)";
    std::optional<double> lost;
    if (agreement) {
      if (const json* sm = object(*agreement, "summary")) lost = number(*sm, "lost_components");
      if (!lost) {
        double n = 0;
        bool any = false;
        for (const Row& r : rows) {
          if (r.lost) {
            n += *r.lost;
            any = true;
          }
        }
        if (any) lost = n;
      }
    }
    if (lost) {
      c.verdict = *lost == 0 ? Verdict::kPass : Verdict::kWarn;
      c.value = fmt_int(*lost) + " lost";
      c.source = "agreement";
      if (auto conn = number(*agreement, "connectivity")) c.source += ", " + fmt(*conn, "%.0f") + "-connected";
    }
    checks.push_back(c);
  }
  {
    Check c{"Tet dihedral angles (smallest)"};
    c.threshold = "pass &#8805; " + fmt(th.min_dihedral_pass_deg) + "&#176;, warn &#8805; " + fmt(th.min_dihedral_warn_deg) + "&#176;";
    if (dihedral.min_deg) {
      c.verdict = grade_high(*dihedral.min_deg, th.min_dihedral_pass_deg, th.min_dihedral_warn_deg);
      c.value = fmt(*dihedral.min_deg, "%.2f") + "&#176;";
      c.source = quality ? "report.json quality" : "report.json tets";
    } else if (tets.tets.empty() && !object(rep, "tets")) {
      c.value = "no tets (surface only)";
    }
    checks.push_back(c);
  }
  {
    Check c{"Surface triangle angles (smallest)"};
    c.threshold = "pass &#8805; " + fmt(th.min_triangle_angle_pass_deg) + "&#176;, warn &#8805; " +
                  fmt(th.min_triangle_angle_warn_deg) + "&#176;";
    if (tri_angles.min_deg) {
      c.verdict = grade_high(*tri_angles.min_deg, th.min_triangle_angle_pass_deg, th.min_triangle_angle_warn_deg);
      c.value = fmt(*tri_angles.min_deg, "%.2f") + "&#176;";
      c.source = html_escape(tri_source);
    }
    checks.push_back(c);
  }
  if (const json* s = object(rep, "surface")) {
    if (const json* h = object(*s, "hausdorff_to_smoothed")) {
      Check c{"Distance to the smoothed surface (Hausdorff)"};
      c.threshold = "pass &#8804; " + fmt(th.smoothed_distance_voxels_pass) + " voxel, warn &#8804; " +
                    fmt(th.smoothed_distance_voxels_warn) + " voxel";
      if (const auto vox = number(*h, "voxels")) {
        c.verdict = grade_low(*vox, th.smoothed_distance_voxels_pass, th.smoothed_distance_voxels_warn);
        c.value = fmt(*vox, "%.2f") + " vox (" + fmt(number(*h, "mm").value_or(0), "%.3g") + " mm)";
        // Where: the sample of the direction that gives the figure.
        const bool forward = number(*h, "smoothed_to_final_mm").value_or(0) >= number(*h, "final_to_smoothed_mm").value_or(0);
        const auto at = h->find(forward ? "smoothed_to_final_at_lps_mm" : "final_to_smoothed_at_lps_mm");
        if (at != h->end() && at->is_array() && at->size() == 3 && (*at)[0].is_number() && (*at)[1].is_number() &&
            (*at)[2].is_number()) {
          c.value += ", largest at (" + fmt((*at)[0].get<double>(), "%.1f") + ", " + fmt((*at)[1].get<double>(), "%.1f") +
                     ", " + fmt((*at)[2].get<double>(), "%.1f") + ") mm LPS, " +
                     (forward ? "a point of the smoothed surface" : "a point of the final surface");
        }
        c.source = "report.json surface.hausdorff_to_smoothed (the surface the tets are built on)";
      }
      checks.push_back(c);
    }
  }
  std::stable_sort(checks.begin(), checks.end(),
                   [](const Check& a, const Check& b) { return static_cast<int>(a.verdict) < static_cast<int>(b.verdict); });
  Verdict overall = Verdict::kNone;
  int n_fail = 0, n_warn = 0, n_pass = 0, n_none = 0;
  for (const Check& c : checks) {
    overall = worse(overall, c.verdict);
    (c.verdict == Verdict::kFail ? n_fail : c.verdict == Verdict::kWarn ? n_warn : c.verdict == Verdict::kPass ? n_pass : n_none)++;
  }

  // ---------- page ----------
  const std::string input_path = input.contains("path") && input["path"].is_string() ? input["path"].get<std::string>() : "";
  const std::string title = options.title.empty() ? "labelmesh report: " + input_path : options.title;
  std::string h;
  h.reserve(1 << 20);
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">"
       "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">"
       "<title>" + html_escape(title) + "</title><style>" + kStyle + "</style></head><body><main>\n";
  h += "<h1>" + html_escape(title) + "</h1><p class=\"sub\">";
  if (const json* prog = object(rep, "program")) {
    h += "labelmesh " + html_escape(prog->value("version", std::string("?"))) + " &#183; command <code>" +
         html_escape(prog->value("command", std::string("?"))) + "</code>";
  }
  if (input.contains("dimensions") && input["dimensions"].is_array() && input["dimensions"].size() == 3) {
    h += " &#183; " + std::to_string(input["dimensions"][0].get<long long>()) + "&#215;" +
         std::to_string(input["dimensions"][1].get<long long>()) + "&#215;" +
         std::to_string(input["dimensions"][2].get<long long>()) + " voxels";
  }
  h += " &#183; spacing " + fmt(volume.spacing[0], "%.4g") + "&#215;" + fmt(volume.spacing[1], "%.4g") + "&#215;" +
       fmt(volume.spacing[2], "%.4g") + " mm &#183; " + fmt_int(static_cast<double>(surface.triangles.size())) +
       " triangles &#183; " + fmt_int(static_cast<double>(tets.tets.size())) + " tets</p>\n";

  h += std::string("<div class=\"banner ") + verdict_class(overall) + "\"><b>" + verdict_text(overall) + "</b><span>" +
       std::to_string(n_fail) + " failed, " + std::to_string(n_warn) + " warnings, " + std::to_string(n_pass) +
       " passed, " + std::to_string(n_none) + " not computed, over " + std::to_string(rows.size()) + " labels</span></div>\n";
  h += "<h2 id=\"summary\">Summary</h2><table class=\"checks\"><thead><tr><th>Check</th><th>Result</th><th>Value (worst case)</th>"
       "<th>Threshold</th><th>Source</th></tr></thead><tbody>\n";
  for (const Check& c : checks) {
    h += "<tr><td>" + html_escape(c.name) + "</td><td>" + badge(c.verdict) + "</td><td>" +
         (c.value.empty() ? std::string("<span class=\"small\">not computed</span>") : c.value) + "</td><td>" +
         c.threshold + "</td><td class=\"small\">" + (c.source.empty() ? "&#8212;" : c.source) + "</td></tr>\n";
  }
  h += "</tbody></table>\n";
  if (!agreement) notes.push_back("Agreement with the segmentation (Dice, surface distance, components): not computed (no \"agreement\" section in report.json).");
  if (!quality) notes.push_back("FE quality section: not computed (no \"quality\" section in report.json); the angle histograms below are computed from the meshes for this page.");
  // Regions touching only along a voxel edge or at a corner: resolved (what changed), or frozen.
  if (const json* contacts = object(rep, "contacts")) {
    std::string n = "Diagonal-only contacts (--resolve-contacts): " + fmt_int(number(*contacts, "contacts_before").value_or(0)) +
                    " found, " + fmt_int(number(*contacts, "contacts_after").value_or(0)) + " left, " +
                    fmt_int(number(*contacts, "voxels_changed").value_or(0)) + " voxels changed";
    if (const auto it = contacts->find("voxel_change_per_label"); it != contacts->end() && it->is_array() && !it->empty()) {
      n += " (net per label:";
      for (const json& l : *it) {
        if (!l.is_object()) continue;
        n += " " + std::to_string(l.value("label", 0)) + ": " + (l.value("voxels", 0) > 0 ? "+" : "") +
             std::to_string(l.value("voxels", 0));
      }
      n += ")";
    }
    if (const auto kl = contacts->find("keep_lone_voxels"); kl != contacts->end() && kl->is_boolean()) {
      n += kl->get<bool>() ? "; voxels that are structures of their own were kept"
                           : "; one-voxel structures could be removed (--contacts-remove-lone-voxels)";
    }
    n += "; report.json lists the changes. The agreement figures compare the meshes with the input as given.";
    notes.push_back(n);
  } else if (const json* s = object(rep, "surface")) {
    const json* raw = object(*s, "raw");
    const json* classes = raw ? object(*raw, "node_classes") : nullptr;
    const auto frozen = classes ? number(*classes, "frozen") : std::nullopt;
    if (frozen && *frozen > 0) {
      notes.push_back(fmt_int(*frozen) + " frozen surface vertices, where regions touch only along a voxel edge or at a corner: "
                      "such a contact pinches a region to a 0-degree wedge. --resolve-contacts changes single voxels to remove "
                      "them (report.json lists the changes); on noisy segmentations that removes most of the worst tets.");
    }
  }
  // TetGen's own trouble: parts run again with its second Steiner-point rule, and a surface
  // the tets could not be built on.
  if (const json* t = object(rep, "tets")) {
    const auto retries = number(*t, "tetgen_steiner_rule_retries");
    const double nonconforming = number(*t, "tetgen_nonconforming_retries").value_or(0);
    if (retries && *retries > 0) {
      const double parts = number(*t, "tetgen_parts").value_or(1);
      const double aborted = *retries - nonconforming;
      const auto of_parts = [&](double k) {
        return parts > 1 ? " on " + fmt_int(k) + " of " + fmt_int(parts) + " parts" : std::string();
      };
      std::string what;
      if (aborted > 0) what = "TetGen aborted" + of_parts(aborted) + " while recovering surface edges";
      if (nonconforming > 0)
        what += (what.empty() ? "TetGen" : "; it") + std::string(" returned tets that did not keep every surface triangle as a face") +
                of_parts(nonconforming);
      notes.push_back(what + ". Those parts were meshed again with its other rule for placing Steiner points (-Y/2); "
                      "the tets were checked and conform to the surface.");
    }
  }
  if (const json* s = object(rep, "surface")) {
    if (const json* fb = object(*s, "remesh_fallback")) {
      const auto reason = fb->find("reason");
      notes.push_back("TetGen failed on the surface after the edge flips and the relaxation" +
                      (reason != fb->end() && reason->is_string() ? " (" + reason->get<std::string>() + ")" : std::string()) +
                      "; the tets and surface.vtp are the surface from before them, with poorer triangles.");
    }
  }
  for (const std::string& n : notes) h += "<div class=\"note\">" + html_escape(n) + "</div>\n";

  // Per-label table.
  h += "<h2 id=\"labels\">Labels <span class=\"small\">(worst first; click a column to sort)</span></h2>\n";
  h += "<div class=\"scroll\"><table class=\"sortable labels\"><thead><tr><th>Status</th><th>Label</th><th>Name</th><th>Voxels</th><th>Volume mm&#179;</th>"
       "<th>Dice</th><th>Volume diff. %</th><th>HD95 mm</th><th>HD95 voxels</th><th>Mean dist. mm</th><th>Max dist. mm</th>"
       "<th>Components in&#8594;out</th><th>Lost comp.</th><th>Tets</th><th>Min dihedral &#176;</th><th>Edge mm (median)</th>"
       "<th>Target edge mm</th><th>Problems</th></tr></thead><tbody>\n";
  for (const Row& r : rows) {
    h += "<tr>" + td(badge(r.verdict), std::to_string(static_cast<int>(r.verdict)), "") +
         td(std::to_string(r.label), std::to_string(r.label)) +
         td("<span class=\"sw\" style=\"background:" + css_color(r.color) + "\"></span>" + html_escape(r.name),
            html_escape(r.name), "") +
         td(fmt_int(static_cast<double>(r.voxels)), std::to_string(r.voxels)) + td_opt(r.volume_mm3, "%.4g") +
         td_opt(r.dice, "%.4f", r.dice ? grade_high(*r.dice, th.dice_pass, th.dice_warn) : Verdict::kNone) +
         td_opt(r.vol_diff, "%+.2f",
                r.vol_diff ? grade_low(std::abs(*r.vol_diff), th.volume_difference_pass, th.volume_difference_warn) : Verdict::kNone) +
         td_opt(r.hd95_mm, "%.3g") +
         td_opt(r.hd95_vox, "%.2f", r.hd95_vox ? grade_low(*r.hd95_vox, th.hd95_voxels_pass, th.hd95_voxels_warn) : Verdict::kNone) +
         td_opt(r.mean_mm, "%.3g") + td_opt(r.max_mm, "%.3g");
    if (r.in_components || r.out_components) {
      h += td(fmt(r.in_components.value_or(NAN), "%.0f") + "&#8594;" + fmt(r.out_components.value_or(NAN), "%.0f"),
              fmt(r.in_components.value_or(0) - r.out_components.value_or(0), "%.0f"));
    } else {
      h += td_opt(std::nullopt);
    }
    h += td_opt(r.lost, "%.0f", r.lost && *r.lost > 0 ? Verdict::kWarn : Verdict::kNone) + td_opt(r.tets, "%.0f") +
         td_opt(r.min_dihedral, "%.2f",
                r.min_dihedral ? grade_high(*r.min_dihedral, th.min_dihedral_pass_deg, th.min_dihedral_warn_deg) : Verdict::kNone);
    h += td_opt(r.edge_median, "%.3g") + td_opt(r.edge_target, "%.3g");
    std::string probs;
    for (const auto& p : r.problems) probs += (probs.empty() ? "" : "; ") + p;
    h += "<td class=\"small\">" + probs + "</td></tr>\n";
  }
  h += "</tbody></table></div>\n";
  if (!vol_diff_source.empty()) h += "<p class=\"small\">Volume difference from " + html_escape(vol_diff_source) + ".</p>\n";

  // Lost components.
  if (agreement) {
    struct Lost { Label label; std::string name; const json* c; double voxels; };
    std::vector<Lost> lost;
    for (const auto& [l, a] : agree_labels) {
      if (const json* lc = array(*a, "lost_components")) {
        for (const json& c : *lc) lost.push_back({l, label_name(l, table), &c, number(c, "voxels").value_or(0)});
      }
    }
    std::stable_sort(lost.begin(), lost.end(), [](const Lost& a, const Lost& b) { return a.voxels > b.voxels; });
    h += "<h3>Lost components (" + std::to_string(lost.size()) + ", largest first)</h3>\n";
    if (lost.empty()) {
      h += "<p class=\"small\">None: every connected component of every label is in the mesh.</p>\n";
    } else {
      h += "<table class=\"sortable\"><thead><tr><th>Label</th><th>Voxels</th><th>Centroid mm</th><th>Index min</th><th>Index max</th></tr></thead><tbody>\n";
      const std::size_t shown = std::min<std::size_t>(lost.size(), 200);
      auto triple = [](const json& c, const char* key, const char* f) {
        std::string s;
        if (c.contains(key) && c[key].is_array()) {
          for (const json& v : c[key]) s += (s.empty() ? "" : ", ") + fmt(v.get<double>(), f);
        }
        return s.empty() ? std::string("&#8212;") : s;
      };
      for (std::size_t i = 0; i < shown; ++i) {
        const Lost& x = lost[i];
        h += "<tr>" + td(html_escape(x.name) + " (" + std::to_string(x.label) + ")", std::to_string(x.label), "") +
             td(fmt_int(x.voxels), fmt(x.voxels, "%.0f")) + "<td>" + triple(*x.c, "centroid_mm", "%.1f") + "</td><td>" +
             triple(*x.c, "index_min", "%.0f") + "</td><td>" + triple(*x.c, "index_max", "%.0f") + "</td></tr>\n";
      }
      h += "</tbody></table>\n";
      if (shown < lost.size()) h += "<p class=\"small\">" + std::to_string(lost.size() - shown) + " smaller ones not listed (see report.json).</p>\n";
    }
  }

  // Slices.
  h += "<h2 id=\"slices\">Slices with the surface's cut contours</h2>\n";
  h += "<p class=\"small\">Voxels in their label colours; white lines: the final surface cut by the slice plane "
       "(through the voxel centres). Pixels are square in mm; letters give the patient directions (L/R, A/P, S/I, LPS frame).</p>\n";
  h += "<div class=\"legend\">";
  for (const Row& r : rows) {
    h += "<span><span class=\"sw\" style=\"background:" + css_color(r.color) + "\"></span>" + html_escape(r.name) + "</span>";
  }
  h += "</div>\n";
  if (volume.voxel_count() == 0 || volume.labels.size() != volume.voxel_count()) {
    h += "<div class=\"note\">No slices: the label volume is empty.</div>\n";
  } else {
    const std::vector<Vec3> ip = surface_points_in_index_space(volume, surface);
    auto crop = [&](const LabelExtent& e, std::array<std::int64_t, 3>& lo, std::array<std::int64_t, 3>& hi) {
      for (int c = 0; c < 3; ++c) {
        const std::int64_t m = std::max<std::int64_t>(2, (e.max[c] - e.min[c] + 1) / 20);
        lo[c] = std::max<std::int64_t>(0, e.min[c] - m);
        hi[c] = std::min<std::int64_t>(volume.dims[c] - 1, e.max[c] + m);
      }
    };
    static const char* kAxisName[] = {"i", "j", "k"};
    auto three = [&](const LabelExtent& e, const std::array<double, 3>& at, int pixels, const std::string& what) {
      std::array<std::int64_t, 3> lo{}, hi{};
      crop(e, lo, hi);
      // One scale for the three slices, so that they compare: the crop's longest side in mm.
      double longest = 0;
      for (int c = 0; c < 3; ++c) longest = std::max(longest, (hi[c] - lo[c] + 1) * volume.spacing[c]);
      const double pixel_mm = longest / std::max(1, pixels);
      std::string g = "<div class=\"gallery\">";
      for (int axis = 2; axis >= 0; --axis) {
        const std::int64_t idx = std::clamp<std::int64_t>(std::llround(at[axis]), 0, volume.dims[axis] - 1);
        const SlicePicture pic = render_slice(volume, surface, ip, axis, idx, lo, hi, pixel_mm, table);
        g += slice_figure(pic, pic.plane + " &#183; " + kAxisName[axis] + " = " + std::to_string(idx) + what + " &#183; " +
                                   fmt(pic.pixel_mm, "%.3g") + " mm/px &#183; " + std::to_string(pic.contour_segments) +
                                   " contour segments");
      }
      return g + "</div>\n";
    };
    std::array<double, 3> mid{};
    for (int c = 0; c < 3; ++c) mid[c] = 0.5 * (extents.all.min[c] + extents.all.max[c]);
    h += three(extents.all, mid, options.slice_pixels, " (centre of the labelled region)");
    if (options.label_slices) {
      int shown = 0;
      for (const Row& r : rows) {
        if (shown >= options.max_label_slices) break;
        for (const auto& [l, e] : extents.per_label) {
          if (l != r.label) continue;
          h += "<h3><span class=\"sw\" style=\"background:" + css_color(r.color) + "\"></span>" + html_escape(r.name) +
               " (" + std::to_string(l) + ") " + badge(r.verdict) + "</h3>\n";
          h += three(e, e.centroid, options.label_slice_pixels, " (label centroid)");
          ++shown;
        }
      }
      if (static_cast<int>(rows.size()) > shown) {
        h += "<p class=\"small\">" + std::to_string(rows.size() - shown) + " more labels without their own slices (at most " +
             std::to_string(options.max_label_slices) + ", worst first).</p>\n";
      }
    }
  }

  // Surface views.
  h += "<h2 id=\"views\">Surface coloured by label</h2>\n";
  if (surface.triangles.empty()) {
    h += "<div class=\"note\">No views: the surface has no triangle.</div>\n";
  } else {
    h += "<div class=\"gallery\">";
    for (const ViewDirection& v : standard_views()) {
      const io::RgbImage img = render_surface_view(surface, v, options.view_pixels, table);
      h += "<figure class=\"view\">" + img_tag(img, v.name + " view") + "<figcaption>" + html_escape(v.name) +
           " view</figcaption></figure>";
    }
    h += "</div>\n<p class=\"small\">Orthographic views, flat Lambert shading, each triangle in the colour of its "
         "non-background label (rendered in process by labelmesh's own z-buffer rasteriser).</p>\n";
  }

  // Charts.
  h += "<h2 id=\"charts\">Mesh quality and volume error</h2><div class=\"charts\">\n";
  if (!dihedral.counts.empty()) {
    h += "<figure>" + svg_histogram(dihedral.edges_deg, dihedral.counts, "tet dihedral angle (degrees)", th.min_dihedral_pass_deg) +
         "<figcaption>Dihedral angles of all tets (" + html_escape(dihedral_source) + "); red: below " +
         fmt(th.min_dihedral_pass_deg) + "&#176;.</figcaption></figure>\n";
  } else {
    h += "<div class=\"note\">Dihedral angles: not computed (no tets).</div>\n";
  }
  if (!tri_angles.counts.empty()) {
    h += "<figure>" + svg_histogram(tri_angles.edges_deg, tri_angles.counts, "surface triangle angle (degrees)",
                                    th.min_triangle_angle_pass_deg) +
         "<figcaption>Angles of all surface triangles (" + html_escape(tri_source) + "); red: below " +
         fmt(th.min_triangle_angle_pass_deg) + "&#176;.</figcaption></figure>\n";
  } else {
    h += "<div class=\"note\">Triangle angles: not computed (no surface).</div>\n";
  }
  {
    std::vector<ScatterPoint> pts;
    for (const Row& r : rows) {
      if (r.vol_diff && r.voxels > 0) {
        pts.push_back({static_cast<double>(r.voxels), *r.vol_diff, r.color,
                       r.name + " (" + std::to_string(r.label) + "): " + std::to_string(r.voxels) + " voxels, " +
                           fmt(*r.vol_diff, "%+.2f") + "%"});
      }
    }
    if (pts.empty()) {
      h += "<div class=\"note\">Volume error against label size: not computed (no per-label volumes).</div>\n";
    } else {
      h += "<figure>" + svg_scatter_logx(pts, "label size (voxels, log scale)", "volume difference %", th.volume_difference_pass,
                                         th.volume_difference_warn) +
           "<figcaption>Per-label volume difference against label size (" + html_escape(vol_diff_source) +
           "); green band: pass (&#177;" + fmt(th.volume_difference_pass) + "%), yellow: warn (&#177;" +
           fmt(th.volume_difference_warn) + "%).</figcaption></figure>\n";
    }
  }
  h += "</div>\n";

  // Bad tets.
  if (quality) {
    if (const json* bad = array(*quality, "bad_tets"); bad && !bad->empty()) {
      h += "<h3>Worst tets (" + std::to_string(bad->size()) + ")</h3><table class=\"sortable\"><thead><tr><th>Tet</th><th>Label</th>"
           "<th>Min dihedral &#176;</th><th>Reason</th></tr></thead><tbody>\n";
      std::size_t n = 0;
      for (const json& b : *bad) {
        if (++n > 100) break;
        h += "<tr>" + td_opt(number(b, "tet"), "%.0f") + td_opt(number(b, "label"), "%.0f") +
             td_opt(number(b, "min_dihedral_deg"), "%.2f") + "<td>" +
             html_escape(b.contains("reason") && b["reason"].is_string() ? b["reason"].get<std::string>() : "") + "</td></tr>\n";
      }
      h += "</tbody></table>\n";
    }
    // Narrowest wedges: a region thinner than this angle around a surface edge bounds its tets
    // there, whatever the tet mesher does.
    if (const json* qs = object(*quality, "surface")) {
      if (const json* wedges = array(*qs, "narrowest_wedges"); wedges && !wedges->empty()) {
        h += "<h3>Narrowest wedges (the " + std::to_string(wedges->size()) + " narrowest under 30&#176;; " +
             fmt(number(*qs, "wedges_under_5_deg").value_or(0), "%.0f") + " under 5&#176;, " +
             fmt(number(*qs, "wedges_under_10_deg").value_or(0), "%.0f") +
             " under 10&#176;)</h3><p class=\"small\">Where a label's region is thinner than this angle around a "
             "surface edge, every tet of that label on the edge has a dihedral angle at most this small: "
             "the surface, not the tet mesher, sets it.</p><table class=\"sortable\"><thead><tr><th>Label</th>"
             "<th>Wedge &#176;</th><th>Surface vertices</th><th>Edge midpoint (LPS mm)</th></tr></thead><tbody>\n";
        for (const json& w : *wedges) {
          std::string verts, where;
          if (w.contains("surface_vertices") && w["surface_vertices"].is_array())
            for (const json& v : w["surface_vertices"]) verts += (verts.empty() ? "" : ", ") + v.dump();
          if (w.contains("midpoint_lps_mm") && w["midpoint_lps_mm"].is_array())
            for (const json& x : w["midpoint_lps_mm"])
              where += (where.empty() ? "" : ", ") + fmt(x.is_number() ? x.get<double>() : 0.0, "%.1f");
          h += "<tr>" + td_opt(number(w, "label"), "%.0f") + td_opt(number(w, "angle_deg"), "%.2f") + "<td>" +
               html_escape(verts) + "</td><td>" + html_escape(where) + "</td></tr>\n";
        }
        h += "</tbody></table>\n";
      }
    }
  }

  // Details.
  h += "<h2 id=\"details\">Run details</h2>\n";
  if (const json* t = object(rep, "timing_seconds")) {
    h += "<table class=\"narrow\"><thead><tr><th>Stage</th><th>Seconds</th></tr></thead><tbody>";
    for (auto it = t->begin(); it != t->end(); ++it) {
      if (it.value().is_number()) h += "<tr><td>" + html_escape(it.key()) + "</td><td class=\"num\">" + fmt(it.value().get<double>(), "%.3f") + "</td></tr>";
    }
    h += "</tbody></table>\n";
  }
  if (const json* cfg = object(rep, "config")) {
    h += "<details><summary>Configuration</summary><table class=\"narrow\"><tbody>";
    for (auto it = cfg->begin(); it != cfg->end(); ++it) {
      h += "<tr><td><code>" + html_escape(it.key()) + "</code></td><td><code>" +
           html_escape(it.value().is_string() ? it.value().get<std::string>() : it.value().dump()) + "</code></td></tr>";
    }
    h += "</tbody></table></details>\n";
  }
  h += "<p class=\"small\">Thresholds are labelmesh's defaults (pipelines::ReportThresholds). The full figures are in report.json beside this file.</p>\n";
  h += "</main><script>" + std::string(kScript) + "</script></body></html>\n";
  return h;
}

Status write_report_html(const std::string& report_json, const LabelVolume& volume, const SurfaceMesh& surface,
                         const TetMesh& tets, const LabelTable& table, const ReportHtmlOptions& options,
                         const std::string& path) {
  LABELMESH_ASSIGN_OR_RETURN(const std::string html, render_report_html(report_json, volume, surface, tets, table, options));
  std::ofstream out(path, std::ios::binary);
  out << html;
  out.close();
  if (!out) return IoError(path + ": cannot write");
  return Status::Ok();
}

}  // namespace labelmesh::pipelines
