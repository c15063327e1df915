// report.html: the pictures' geometry (square pixels in mm, radiological orientation from the
// direction matrix, cut contours on the label boundaries), the summary's grading against the
// thresholds with and without the "agreement"/"quality" sections, the CLI's --no-html and
// --report-label-slices, and the page in a real browser (headless Chromium): no console error,
// every image decodes, tables sort, and the label colours are in the screenshot's pixels.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "../../pipelines/src/report/report_parts.h"
#include "labelmesh/pipelines/pipeline.h"
#include "labelmesh/pipelines/report_html.h"
#include "synthetic_volumes.h"

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace labelmesh;
namespace report = labelmesh::pipelines::report;

namespace {

// 30 x 24 x 12 voxels of 0.8 x 0.8 x 2.0 mm, rotated 180 degrees about z (i -> -x, j -> -y, as
// a NIfTI stored in RAS order reads in LPS). Label 1 fills high i, labels 2 and 3 low i.
LabelVolume rotated_boxes() {
  LabelVolume v = labelmesh::testing::make_volume(30, 24, 12, [](auto i, auto j, auto k) -> Label {
    if (j < 4 || j > 19 || k < 2 || k > 9 || i < 4 || i > 25) return 0;
    if (i >= 16) return 1;
    return j <= 8 ? 3 : 2;
  }, {0.8, 0.8, 2.0}, {10, -5, 3});
  v.direction = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
  return v;
}

LabelTable table_for_test() {
  LabelTable t;
  t[1] = {"cortex", {0.9, 0.6, 0.2}};
  t[2] = {"white matter", {0.2, 0.5, 0.9}};
  // label 3 without a table entry: palette colour, "label 3".
  return t;
}

struct Meshed {
  LabelVolume volume;
  pipelines::PipelineResult result;
};

const Meshed& meshed() {
  static const Meshed m = [] {
    Meshed x;
    x.volume = rotated_boxes();
    pipelines::PipelineOptions o;
    o.threads = 2;
    auto r = pipelines::run_pipeline(x.volume, table_for_test(), o);
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (r.ok()) x.result = std::move(r).value();
    return x;
  }();
  return m;
}

// report.json of the run, as the CLI would write it (input section with the labels).
json base_report(const Meshed& m) {
  json rep = json::parse(m.result.report_json);
  // The pipeline computes these sections itself now; the tests add their own (add_sections) or
  // none (to see "not computed").
  rep.erase("agreement");
  rep.erase("quality");
  rep["program"] = {{"name", "labelmesh"}, {"version", "test"}, {"command", "mesh"}};
  rep["input"] = {{"path", "rotated_boxes"}, {"dimensions", m.volume.dims}};
  return rep;
}

// The "agreement" and "quality" sections of the schemas, with values chosen to hit each grade.
void add_sections(json& rep) {
  auto lab = [](Label l, double dice, double vd, double hd95v, json lost) {
    return json{{"label", l}, {"name", "x"}, {"input_voxels", 1000}, {"mesh_voxels", 990}, {"dice", dice},
                {"input_volume_mm3", 1280.0}, {"mesh_volume_mm3", 1270.0}, {"volume_difference_percent", vd},
                {"distance_mm", {{"mean", 0.2}, {"hd95", hd95v * 0.8}, {"max", 1.5}}},
                {"distance_voxels", {{"mean", 0.25}, {"hd95", hd95v}, {"max", 1.9}}},
                {"input_components", 1 + lost.size()}, {"mesh_components", 1}, {"lost_components", lost}};
  };
  json lost = json::array({{{"voxels", 5}, {"centroid_mm", {1.5, 2.5, 3.5}}, {"index_min", {4, 9, 2}}, {"index_max", {5, 10, 3}}}});
  rep["agreement"] = {{"source", "tets"}, {"voxelisation", "exact point-in-tet on voxel centres"},
                      {"distance_sampling", "surface samples to voxel faces"}, {"connectivity", 6},
                      {"per_label", {lab(1, 0.99, 0.5, 0.5, json::array()), lab(2, 0.85, -1.0, 0.8, lost),
                                     lab(3, 0.95, 3.0, 2.5, json::array())}},
                      {"summary", {{"min_dice", 0.85}, {"min_dice_label", 2}, {"max_hd95_mm", 2.0}, {"max_hd95_label", 3},
                                   {"worst_volume_difference_percent", 3.0}, {"lost_components", 1},
                                   {"labels_missing", json::array()}}},
                      {"seconds", 0.1}};
  const auto edges = report::default_dihedral_edges();
  json per = json::array();
  for (Label l = 1; l <= 3; ++l) {
    json h = json::array();
    for (std::size_t b = 0; b + 1 < edges.size(); ++b) h.push_back(b == 8 ? 500 : 10 * l);
    per.push_back({{"label", l}, {"tets", 700}, {"min_dihedral_deg", 15.0 + l}, {"max_dihedral_deg", 150.0},
                   {"dihedral_histogram", h}, {"max_radius_edge", 1.8}, {"max_aspect_ratio", 4.0},
                   {"min_scaled_jacobian", 0.2}, {"edge_length_mm", {{"median", 1.0}, {"min", 0.3}, {"max", 2.0}}}});
  }
  const auto tri_edges = report::default_triangle_angle_edges();
  json th = json::array();
  for (std::size_t b = 0; b + 1 < tri_edges.size(); ++b) th.push_back(b < 2 ? 0 : 40);
  rep["quality"] = {{"dihedral_bins_deg", edges}, {"per_label", per},
                    {"surface", {{"triangle_angle_bins_deg", tri_edges}, {"triangle_angle_histogram", th},
                                 {"min_triangle_angle_deg", 12.0}}},
                    {"bad_tets", json::array({{{"tet", 7}, {"label", 2}, {"min_dihedral_deg", 16.0}, {"reason", "sliver (test)"}}})}};
}

std::string render(const json& rep, const pipelines::ReportHtmlOptions& o = {}) {
  const Meshed& m = meshed();
  auto html = pipelines::render_report_html(rep.dump(), m.volume, m.result.surface, m.result.tets, table_for_test(), o);
  EXPECT_TRUE(html.ok()) << html.status().message();
  return html.ok() ? *html : std::string();
}

// The badge of the summary row named `check` ("pass", "warn", "fail", "none"), or "".
std::string badge_of(const std::string& html, const std::string& check) {
  const auto at = html.find("<tr><td>" + check + "</td><td><span class=\"badge ");
  if (at == std::string::npos) return "";
  const auto from = html.find("badge ", at) + 6;
  return html.substr(from, html.find('"', from) - from);
}

// Labels of the per-label table's rows, in page order.
std::vector<int> label_order(const std::string& html) {
  std::vector<int> out;
  const auto start = html.find("<table class=\"sortable labels\">");
  const auto end = html.find("</table>", start);
  const std::string t = html.substr(start, end - start);
  static const std::regex row(R"re(<tr><td class="" data-v="\d+"><span class="badge [a-z]+">[^<]*</span></td><td class="num" data-v="(\d+)">)re");
  for (auto it = std::sregex_iterator(t.begin(), t.end(), row); it != std::sregex_iterator(); ++it) {
    out.push_back(std::stoi((*it)[1]));
  }
  return out;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(ReportSlice, SquarePixelsInMmAndRadiologicalOrientation) {
  const Meshed& m = meshed();
  ASSERT_FALSE(m.result.surface.triangles.empty());
  const auto ip = report::surface_points_in_index_space(m.volume, m.result.surface);
  const std::array<std::int64_t, 3> lo{0, 0, 0}, hi{29, 23, 11};
  const double px = 0.2;  // mm per pixel
  // Axial (k fixed): 30 x 0.8 mm wide, 24 x 0.8 mm high.
  const auto ax = report::render_slice(m.volume, m.result.surface, ip, 2, 5, lo, hi, px, table_for_test());
  EXPECT_EQ(ax.plane, "axial");
  EXPECT_EQ(ax.image.width, 120);
  EXPECT_EQ(ax.image.height, 96);
  // i -> -x (R), j -> -y (A): radiological axial puts R on the left and A on top, so high i
  // (label 1) is on the left and high j at the top.
  EXPECT_EQ(std::string(ax.letters.begin(), ax.letters.end()), "RLAP");
  const report::Rgb c1 = report::label_color(1, table_for_test());
  int left = 0, right = 0;
  for (int y = 0; y < ax.image.height; ++y) {
    for (int x = 0; x < ax.image.width; ++x) {
      const std::uint8_t* p = &ax.image.rgb[3 * (y * ax.image.width + x)];
      if (p[0] == c1[0] && p[1] == c1[1] && p[2] == c1[2]) (x < ax.image.width / 2 ? left : right)++;
    }
  }
  EXPECT_GT(left, 1000);
  EXPECT_EQ(right, 0);
  // Coronal (j fixed): 30 x 0.8 mm wide, 12 x 2.0 mm high: anisotropic spacing, square pixels.
  const auto co = report::render_slice(m.volume, m.result.surface, ip, 1, 12, lo, hi, px, table_for_test());
  EXPECT_EQ(co.plane, "coronal");
  EXPECT_EQ(co.image.width, 120);
  EXPECT_EQ(co.image.height, 120);
  EXPECT_EQ(std::string(co.letters.begin(), co.letters.end()), "RLSI");
}

TEST(ReportSlice, CutContoursLieOnTheLabelBoundaries) {
  const Meshed& m = meshed();
  const auto ip = report::surface_points_in_index_space(m.volume, m.result.surface);
  const std::array<std::int64_t, 3> lo{0, 0, 0}, hi{29, 23, 11};
  const auto pic = report::render_slice(m.volume, m.result.surface, ip, 2, 5, lo, hi, 0.1, table_for_test());
  EXPECT_GT(pic.contour_segments, 20);
  // Independent check in voxel terms: each white pixel's position maps back to a continuous
  // index; within 1 voxel of it the label must change (the smoothed surface stays within a
  // voxel of the boundary of these boxes).
  const auto& img = pic.image;
  const double vox = 0.8 / 0.1;  // pixels per voxel in both directions
  int white = 0, off = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = &img.rgb[3 * (y * img.width + x)];
      if (p[0] != 255 || p[1] != 255 || p[2] != 255) continue;
      ++white;
      const double i = 29.5 - (x + 0.5) / vox, j = 23.5 - (y + 0.5) / vox;  // flipped both ways
      bool boundary = false;
      for (int di = -1; di <= 1 && !boundary; ++di) {
        for (int dj = -1; dj <= 1 && !boundary; ++dj) {
          const auto a = m.volume.at(std::lround(i), std::lround(j), 5);
          const auto b = m.volume.at(std::lround(i + di), std::lround(j + dj), 5);
          boundary = a != b;
        }
      }
      if (!boundary) ++off;
    }
  }
  EXPECT_GT(white, 500);
  EXPECT_EQ(off, 0) << off << " of " << white << " contour pixels are not next to a label boundary";
}

TEST(ReportHtml, SectionsAbsentSayNotComputed) {
  const std::string html = render(base_report(meshed()));
  EXPECT_EQ(badge_of(html, "Dice per label (lowest)"), "none");
  EXPECT_EQ(badge_of(html, "Surface distance HD95 per label (largest, voxels)"), "none");
  EXPECT_EQ(badge_of(html, "Connected components kept"), "none");
  EXPECT_EQ(badge_of(html, "Surface closed (every label&#39;s boundary without open edges)"), "pass");
  EXPECT_EQ(badge_of(html, "Every input label present in the mesh"), "pass");
  EXPECT_NE(html.find("not computed (no &quot;agreement&quot; section"), std::string::npos);
  // The angle histograms are computed from the meshes instead.
  EXPECT_NE(html.find("computed from the tets for this page"), std::string::npos);
  EXPECT_NE(html.find("computed from the surface for this page"), std::string::npos);
  EXPECT_EQ(count(html, "<svg class=\"chart\""), 3);
  EXPECT_EQ(count(html, "<img src=\"data:image/png;base64,"), 3 + 4);  // slices + views
  // Self-contained: no reference to anything outside the file.
  EXPECT_EQ(html.find("http://www.w3.org/2000/svg") == std::string::npos, false);
  EXPECT_EQ(count(html, "src=\"http"), 0);
  EXPECT_EQ(count(html, "href=\"http"), 0);
  EXPECT_EQ(count(html, "url("), 0);
}

TEST(ReportHtml, GradesAgainstThresholdsAndPutsTheWorstFirst) {
  json rep = base_report(meshed());
  add_sections(rep);
  const std::string html = render(rep);
  EXPECT_EQ(badge_of(html, "Dice per label (lowest)"), "warn");  // 0.85: warn band [0.8, 0.9)
  EXPECT_EQ(badge_of(html, "Surface distance HD95 per label (largest, voxels)"), "fail");  // 2.5 > 2
  EXPECT_EQ(badge_of(html, "Volume difference per label (largest |%|)"), "warn");  // 3 % in (2, 5]
  EXPECT_EQ(badge_of(html, "Connected components kept"), "warn");
  EXPECT_EQ(badge_of(html, "Tet dihedral angles (smallest)"), "pass");  // 16 deg from quality
  EXPECT_EQ(badge_of(html, "Surface triangle angles (smallest)"), "pass");
  EXPECT_NE(html.find("<div class=\"banner fail\">"), std::string::npos);
  // The summary lists failures first.
  EXPECT_LT(html.find("Surface distance HD95 per label"), html.find("Dice per label (lowest)"));
  // Per-label rows: label 3 fails (HD95), label 2 warns (Dice), label 1 passes.
  EXPECT_EQ(label_order(html), (std::vector<int>{3, 2, 1}));
  EXPECT_NE(html.find("Lost components (1, largest first)"), std::string::npos);
  EXPECT_NE(html.find("sliver (test)"), std::string::npos);
  EXPECT_NE(html.find("Dihedral angles of all tets (report.json quality)"), std::string::npos);
  // Names and colours from the table, palette otherwise.
  EXPECT_NE(html.find("white matter"), std::string::npos);
  EXPECT_NE(html.find("label 3"), std::string::npos);
  EXPECT_NE(html.find(report::css_color(report::label_color(1, table_for_test()))), std::string::npos);
  // Per-label slices on request: three more per label.
  pipelines::ReportHtmlOptions o;
  o.label_slices = true;
  EXPECT_EQ(count(render(rep, o), "<img src=\"data:image/png;base64,"), 3 + 3 * 3 + 4);
}

// Large counts in notes keep their thin-space thousands separator as a character: notes are
// escaped as text, and an HTML entity there showed literally ("2&#8201;328 frozen ...").
TEST(ReportHtml, ThousandsInNotesReadAsNumbers) {
  json rep = base_report(meshed());
  rep["surface"]["raw"]["node_classes"] = {{"frozen", 2328}};
  const std::string html = render(rep);
  EXPECT_NE(html.find("2\u2009328 frozen surface vertices"), std::string::npos);
  EXPECT_EQ(html.find("&amp;#8201;"), std::string::npos);
}

TEST(ReportHtml, NotesTetgenRetriesAndTheRemeshFallback) {
  json rep = base_report(meshed());
  add_sections(rep);
  EXPECT_EQ(count(render(rep), "-Y/2"), 0);
  EXPECT_EQ(count(render(rep), "from before them"), 0);
  rep["tets"]["tetgen_parts"] = 5;
  rep["tets"]["tetgen_steiner_rule_retries"] = 1;
  rep["surface"]["remesh_fallback"] = {{"reason", "part 3 of 5: TetGen aborted"}, {"note", "x"}};
  const std::string html = render(rep);
  EXPECT_EQ(count(html, "TetGen aborted on 1 of 5 parts"), 1);
  EXPECT_EQ(count(html, "(part 3 of 5: TetGen aborted); the tets and surface.vtp are the surface from before them"), 1);
  rep["tets"]["tetgen_parts"] = 1;
  EXPECT_EQ(count(render(rep), "TetGen aborted while recovering surface edges. Those parts"), 1);
  // A retry because the tets did not keep the surface, next to one because TetGen aborted.
  rep["tets"]["tetgen_parts"] = 5;
  rep["tets"]["tetgen_steiner_rule_retries"] = 3;
  rep["tets"]["tetgen_nonconforming_retries"] = 1;
  const std::string both = render(rep);
  EXPECT_EQ(count(both, "TetGen aborted on 2 of 5 parts while recovering surface edges; it returned tets that did not keep "
                        "every surface triangle as a face on 1 of 5 parts."), 1) << both;
  rep["tets"]["tetgen_steiner_rule_retries"] = 1;
  EXPECT_EQ(count(render(rep), "TetGen returned tets that did not keep every surface triangle as a face on 1 of 5 parts."), 1);
}

TEST(ReportHtml, ShowsTheSizingReachedAndWarnsFarFromTheTarget) {
  // Tet edges have a median of 1.0 mm on every label (add_sections); a sizing of 1.1 mm holds for
  // labels 1 and 3, label 2 asked for 2 mm: only label 2 gets the warning.
  json rep = base_report(meshed());
  add_sections(rep);
  rep["simplification"]["sizing"] = {{"edge_length_mm", 1.1},
                                     {"per_label", json::array({{{"label", 2}, {"edge_length_mm", 2.0}, {"from", "option"}}})}};
  const std::string html = render(rep);
  EXPECT_NE(html.find("<th>Target edge mm</th>"), std::string::npos);
  EXPECT_EQ(count(html, "median edge 1.00 mm, target 2.00 mm"), 1);
  EXPECT_EQ(count(html, "target 1.10 mm"), 0);
  // Without a sizing the target column is empty and nothing warns about edges.
  json plain = base_report(meshed());
  add_sections(plain);
  EXPECT_EQ(count(render(plain), "median edge"), 0);
}

TEST(ReportHtml, RejectsAReportThatIsNotJson) {
  const Meshed& m = meshed();
  auto r = pipelines::render_report_html("{oops", m.volume, m.result.surface, m.result.tets, {}, {});
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
}

// ---------- CLI ----------

std::string run(const std::string& cmd, int* code) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  *code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("labelmesh_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ReportHtmlCli, WrittenByDefaultOffWithNoHtml) {
  const fs::path d = fresh_dir("cli");
  int code = -1;
  std::string out = run(std::string(LABELMESH_CLI) + " demo --size 28 -q --report-label-slices -o " + (d / "a").string(), &code);
  ASSERT_EQ(code, 0) << out;
  ASSERT_TRUE(fs::exists(d / "a" / "report.html"));
  const json rep = json::parse(slurp(d / "a" / "report.json"));
  ASSERT_TRUE(rep["timing_seconds"].contains("report_html"));
  EXPECT_GT(rep["timing_seconds"]["report_html"].get<double>(), 0.0);
  const auto files = rep["outputs"]["files"];
  EXPECT_NE(std::find(files.begin(), files.end(), "report.html"), files.end());
  const std::string html = slurp(d / "a" / "report.html");
  const int labels = static_cast<int>(rep["input"]["labels"].size()) - 1;  // without background
  EXPECT_EQ(count(html, "<img src=\"data:image/png;base64,"), 3 + 3 * labels + 4);
  EXPECT_NE(html.find("segment_1"), std::string::npos);
  // --space RAS writes RAS meshes, but the page shows them over the image in its own frame:
  // the same cut contours as the LPS run.
  out = run(std::string(LABELMESH_CLI) + " demo --size 28 -q --space RAS -o " + (d / "ras").string(), &code);
  ASSERT_EQ(code, 0) << out;
  static const std::regex segments(R"re((\d+) contour segments)re");
  auto segment_counts = [](const std::string& page) {
    std::vector<std::string> n;
    for (auto it = std::sregex_iterator(page.begin(), page.end(), segments); it != std::sregex_iterator(); ++it) n.push_back((*it)[1]);
    return n;
  };
  const std::string ras_html = slurp(d / "ras" / "report.html");
  const auto main_slices = [](const std::string& page) {  // the three main slices
    const auto from = page.find("<h2 id=\"slices\">");
    return page.substr(from, page.find("<h3>", from) - from);
  };
  const auto lps_counts = segment_counts(main_slices(html));
  ASSERT_EQ(lps_counts.size(), 3u);
  EXPECT_EQ(segment_counts(main_slices(ras_html)), lps_counts);
  for (const auto& n : lps_counts) EXPECT_GT(std::stoi(n), 10);
  out = run(std::string(LABELMESH_CLI) + " demo --size 28 -q --no-html -o " + (d / "b").string(), &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_TRUE(fs::exists(d / "b" / "report.json"));
  EXPECT_FALSE(fs::exists(d / "b" / "report.html"));
  EXPECT_FALSE(json::parse(slurp(d / "b" / "report.json"))["timing_seconds"].contains("report_html"));
  fs::remove_all(d);
}

// ---------- the page in a real browser ----------

const char* kChromium = "/usr/bin/chromium";

std::string chromium(const fs::path& dir, const std::string& args, int* code) {
  const std::string cmd = std::string("timeout 120 ") + kChromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --hide-scrollbars --user-data-dir=" + (dir / "profile").string() + " " + args;
  return run(cmd, code);
}

TEST(ReportHtmlBrowser, LoadsWithoutErrorsImagesDecodeColoursVisible) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium not installed (" << kChromium << "); CI installs it";
  json rep = base_report(meshed());
  add_sections(rep);
  const std::string html = render(rep);
  const fs::path d = fresh_dir("browser");
  // The checker goes first in <head>: it records errors, CSP violations (any attempt to load
  // something from outside the file) and, on load, whether every image decoded; then it sorts
  // the label table by clicking its "Label" header and reads the order back.
  const std::string checker = R"JS(<script>
window.__errors=[];
window.addEventListener('error',function(e){__errors.push('error: '+(e.message||e.type));},true);
document.addEventListener('securitypolicyviolation',function(e){__errors.push('csp: '+e.blockedURI);});
(function(){var ce=console.error;console.error=function(){__errors.push('console.error: '+Array.prototype.join.call(arguments,' '));ce.apply(console,arguments);};})();
window.addEventListener('load',function(){
  var imgs=document.images,bad=0;
  for(var i=0;i<imgs.length;i++){if(!(imgs[i].complete&&imgs[i].naturalWidth>0))bad++;}
  var t=document.querySelector('table.labels'),th=t.tHead.rows[0].cells[1];th.click();
  var order=[];for(var r=0;r<t.tBodies[0].rows.length;r++)order.push(parseInt(t.tBodies[0].rows[r].cells[1].textContent));
  var pre=document.createElement('pre');pre.id='__check';
  pre.textContent='CHECK'+JSON.stringify({images:imgs.length,bad:bad,errors:__errors,sorted:order})+'KCEHC';
  document.body.appendChild(pre);
});
</script>)JS";
  std::string page = html;
  page.insert(page.find("<head>") + 6, checker);
  {
    std::ofstream(d / "checked.html") << page;
    std::ofstream(d / "report.html") << html;
  }
  int code = -1;
  const std::string dom = chromium(d, "--virtual-time-budget=5000 --dump-dom file://" + (d / "checked.html").string(), &code);
  ASSERT_EQ(code, 0) << dom.substr(0, 2000);
  const auto a = dom.find("CHECK{"), b = dom.find("}KCEHC");
  ASSERT_TRUE(a != std::string::npos && b != std::string::npos) << "checker did not run:\n" << dom.substr(0, 2000);
  const json check = json::parse(dom.substr(a + 5, b - a - 4));
  EXPECT_EQ(check["images"].get<int>(), 3 + 4);
  EXPECT_EQ(check["bad"].get<int>(), 0);
  EXPECT_TRUE(check["errors"].empty()) << check["errors"].dump();
  EXPECT_EQ(check["sorted"], json::array({1, 2, 3}));

  // Screenshot of the page as shipped; the label colours must cover real areas (slices), more
  // than the swatches in the tables and legend could (each under 500 px).
  const std::string shot = (d / "shot.png").string();
  const std::string log = chromium(d, "--screenshot=" + shot + " --window-size=1280,2400 file://" + (d / "report.html").string(), &code);
  ASSERT_EQ(code, 0) << log.substr(0, 2000);
  ASSERT_TRUE(fs::exists(shot)) << log.substr(0, 2000);
  std::string colours;
  for (Label l : {1, 2, 3}) colours += " " + report::css_color(report::label_color(l, table_for_test())).substr(1);
  const std::string py = run(std::string(LABELMESH_SYSTEM_PYTHON) + " " + LABELMESH_TEST_DATA_DIR +
                                 "/../pipelines/check_report_screenshot.py " + shot + colours, &code);
  ASSERT_EQ(code, 0) << py;
  const json px = json::parse(py.substr(py.find('{')));
  EXPECT_EQ(px["width"].get<int>(), 1280);
  for (auto& [c, n] : px["counts"].items()) EXPECT_GT(n.get<int>(), 1500) << "colour #" << c << " hardly in the screenshot";
  if (!std::getenv("LABELMESH_KEEP_TEST_OUTPUT")) fs::remove_all(d);  // keep to look at the page
}

}  // namespace
