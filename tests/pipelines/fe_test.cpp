// FE-grade tets end to end: the report's "quality" section against an independent computation
// from tets.vtu (numpy, tests/io/check_tets.py dihedral), the sliver pass's effect, the hard
// bound --require-min-dihedral (exit 5), and CalculiX solving a static case on the tets.inp of
// the demo and of the liver-fe preset (tests/pipelines/ccx_static.py).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "run_shell.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using labelmesh::testing::RunResult;

RunResult run_command(const std::string& cmd) { return labelmesh::testing::run_shell(cmd); }

RunResult cli(const std::string& args) { return run_command(std::string(LABELMESH_CLI) + " " + args); }

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("labelmesh_fe_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// The last line of a script's output, as JSON.
json script(const std::string& name, const std::string& args) {
  const std::string path = std::string(LABELMESH_TEST_DATA_DIR) + "/../" + name;
  const RunResult r = run_command(std::string(LABELMESH_SYSTEM_PYTHON) + " " + path + " " + args);
  EXPECT_EQ(r.code, 0) << r.output;
  const auto end = r.output.find_last_not_of("\n");
  const auto start = r.output.rfind('\n', end);
  return json::parse(r.output.substr(start == std::string::npos ? 0 : start + 1, end + 1));
}

json dihedrals(const fs::path& vtu) {
  json j = script("io/check_tets.py", "dihedral " + vtu.string());
  EXPECT_TRUE(j["ok"].get<bool>()) << j.dump();
  return j;
}

// The worst of (smallest dihedral angle, 180 - largest) in dihedrals()' figures, degrees.
double worst_angle(const json& d) {
  return std::min(d["min_dihedral_deg"].get<double>(), 180 - d["max_dihedral_deg"].get<double>());
}

// `mesh FILE -q --formats FORMATS` into out/off with off_args and into out/on with on_args; false
// (and a test failure with the CLI's output) when either run fails.
bool mesh_off_and_on(const fs::path& out, const std::string& file, const std::string& formats,
                     const std::string& off_args, const std::string& on_args) {
  for (const auto& [dir, args] : {std::pair{"off", off_args}, std::pair{"on", on_args}}) {
    const RunResult r = cli("mesh " + file + " -q --formats " + formats + " " + args + " -o " + (out / dir).string());
    EXPECT_EQ(r.code, 0) << r.output;
    if (r.code != 0) return false;
  }
  return true;
}

void expect_quality_section(const json& rep, const json& independent) {
  ASSERT_TRUE(rep.contains("quality"));
  const json& q = rep["quality"];
  const std::vector<double> bins{0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 165, 170, 175, 180};
  EXPECT_EQ(q["dihedral_bins_deg"].get<std::vector<double>>(), bins);
  std::int64_t tets = 0;
  double lo = 180, hi = 0;
  for (const json& l : q["per_label"]) {
    const std::string key = std::to_string(l["label"].get<int>());
    ASSERT_TRUE(independent["per_label"].contains(key)) << key;
    const json& ind = independent["per_label"][key];
    EXPECT_EQ(l["tets"], ind["tets"]);
    EXPECT_NEAR(l["min_dihedral_deg"].get<double>(), ind["min"].get<double>(), 1e-6) << key;
    EXPECT_NEAR(l["max_dihedral_deg"].get<double>(), ind["max"].get<double>(), 1e-6) << key;
    std::int64_t angles = 0;
    for (const json& c : l["dihedral_histogram"]) angles += c.get<std::int64_t>();
    EXPECT_EQ(l["dihedral_histogram"].size(), bins.size() - 1);
    EXPECT_EQ(angles, 6 * l["tets"].get<std::int64_t>());
    EXPECT_GE(l["max_radius_edge"].get<double>(), std::sqrt(6.0) / 4 - 1e-9);
    EXPECT_GE(l["max_aspect_ratio"].get<double>(), 1 - 1e-9);
    EXPECT_GT(l["min_scaled_jacobian"].get<double>(), 0);
    EXPECT_LE(l["min_scaled_jacobian"].get<double>(), 1);
    const json& e = l["edge_length_mm"];
    EXPECT_LE(e["min"].get<double>(), e["median"].get<double>());
    EXPECT_LE(e["median"].get<double>(), e["max"].get<double>());
    tets += l["tets"].get<std::int64_t>();
    lo = std::min(lo, l["min_dihedral_deg"].get<double>());
    hi = std::max(hi, l["max_dihedral_deg"].get<double>());
  }
  EXPECT_EQ(tets, independent["tets"].get<std::int64_t>());
  const json& s = q["surface"];
  EXPECT_EQ(s["triangle_angle_bins_deg"].size(), 37u);
  std::int64_t angles = 0;
  for (const json& c : s["triangle_angle_histogram"]) angles += c.get<std::int64_t>();
  EXPECT_EQ(angles, 3 * rep["surface"]["triangles"].get<std::int64_t>());
  EXPECT_GT(s["min_triangle_angle_deg"].get<double>(), 0);
  // Narrow wedges, narrowest first; a label's tets can be no better than its narrowest wedge
  // (the tets conform to the surface), which ties the two computations together.
  ASSERT_TRUE(s.contains("narrowest_wedges"));
  double previous = 0;
  std::map<int, double> narrowest;
  for (const json& w : s["narrowest_wedges"]) {
    const double a = w["angle_deg"].get<double>();
    EXPECT_GE(a, previous);
    EXPECT_LT(a, 30);
    previous = a;
    const int l = w["label"].get<int>();
    EXPECT_NE(l, 0);
    if (!narrowest.count(l)) narrowest[l] = a;
    EXPECT_EQ(w["surface_vertices"].size(), 2u);
  }
  EXPECT_LE(s["wedges_under_5_deg"].get<int>(), s["wedges_under_10_deg"].get<int>());
  for (const json& l : q["per_label"])
    if (auto it = narrowest.find(l["label"].get<int>()); it != narrowest.end())
      EXPECT_LE(l["min_dihedral_deg"].get<double>(), it->second + 1e-6) << "label " << l["label"];
  for (const json& b : q["bad_tets"]) {
    EXPECT_TRUE(b["min_dihedral_deg"].get<double>() < q["targets"]["min_dihedral_deg"].get<double>() ||
                b["max_dihedral_deg"].get<double>() > q["targets"]["max_dihedral_deg"].get<double>());
    EXPECT_FALSE(b["reason"].get<std::string>().empty());
    EXPECT_GE(b["surface_vertices"].get<int>(), 0);
    EXPECT_LE(b["surface_vertices"].get<int>(), 4);
  }
}

// Runs ccx on a tets.inp; the displaced set must move by 0.1 mm along z, the fixed one not at all.
void expect_ccx_solves(const fs::path& inp, const fs::path& work) {
  const json j = script("pipelines/ccx_static.py", inp.string() + " " + work.string());
  ASSERT_EQ(j["ccx_rc"], 0) << j["log_tail"].get<std::string>();
  ASSERT_TRUE(j.contains("displaced_u")) << j.dump();
  EXPECT_EQ(j["fixed_u"]["nodes"], j["fixed_nodes"]);
  EXPECT_EQ(j["displaced_u"]["nodes"], j["displaced_nodes"]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(j["fixed_u"]["min"][k].get<double>(), 0, 1e-12);
    EXPECT_NEAR(j["fixed_u"]["max"][k].get<double>(), 0, 1e-12);
  }
  EXPECT_NEAR(j["displaced_u"]["min"][2].get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(j["displaced_u"]["max"][2].get<double>(), 0.1, 1e-9);
  // The displaced set is not held in x and y: the solution moves it a little there too.
  EXPECT_GT(std::abs(j["displaced_u"]["max"][0].get<double>()) + std::abs(j["displaced_u"]["min"][0].get<double>()), 0);
}

TEST(FeQuality, ReportMatchesTheVtuAndCalculixSolvesTheDemo) {
  const fs::path out = temp_dir("demo");
  const RunResult r = cli("demo --size 32 -q -o " + out.string() + " --formats vtu,inp");
  ASSERT_EQ(r.code, 0) << r.output;
  const json rep = read_json(out / "report.json");
  const json ind = dihedrals(out / "tets.vtu");
  expect_quality_section(rep, ind);
  EXPECT_EQ(rep["quality"]["bad_tets_total"], ind["outside_10_165"]);
  // Volumes: each label's tets fill the volume its surface encloses.
  for (const json& l : rep["tets"]["per_label"])
    EXPECT_NEAR(l["volume_mm3"].get<double>(), l["surface_volume_mm3"].get<double>(),
                1e-9 * l["surface_volume_mm3"].get<double>());
  expect_ccx_solves(out / "tets.inp", out / "ccx");
  fs::remove_all(out);
}

// Sizing (--edge-length, --edge-length-label): each label's median tet edge, computed from
// tets.vtu with numpy, is within 30% of its target, and halving every length gives about 8x the
// tets. Demo at 48^3: 4.17 mm voxels; 8 mm edges, 4 mm in the vessel (label 9), then half that.
TEST(FeQuality, EdgeLengthSetsTheElementSizePerLabel) {
  const fs::path out = temp_dir("sizing");
  std::map<double, json> edges;
  for (double len : {8.0, 4.0}) {
    const fs::path dir = out / std::to_string(int(len));
    const std::string args = "demo --size 48 -q --formats vtu --elements-across 0 -o " + dir.string() + " --edge-length " +
                             std::to_string(len) + " --edge-length-label 9:" + std::to_string(len / 2);
    const RunResult r = cli(args);
    ASSERT_EQ(r.code, 0) << r.output;
    edges[len] = script("io/check_tets.py", "edges " + (dir / "tets.vtu").string());
    ASSERT_TRUE(edges[len]["ok"].get<bool>()) << edges[len].dump();
    for (const auto& [label, e] : edges[len]["per_label"].items()) {
      const double target = label == "9" ? len / 2 : len;
      EXPECT_NEAR(e["median"].get<double>(), target, 0.3 * target) << "label " << label << ", --edge-length " << len;
    }
    const json rep = read_json(dir / "report.json");
    EXPECT_EQ(rep["simplification"]["sizing"]["edge_length_mm"].get<double>(), len);
    EXPECT_EQ(rep["simplification"]["sizing"]["per_label"][0]["label"], 9);
    // Every label keeps its volume (tets against the voxels).
    for (const json& l : rep["surface"]["volume_per_label"]) {
      if (l["voxel_mm3"].get<double>() < 1000 * rep["input"]["voxel_volume_mm3"].get<double>()) continue;
      EXPECT_LT(std::abs(l["final_change_percent"].get<double>()), 1.0) << "label " << l["label"];
    }
  }
  const double ratio = edges[4.0]["tets"].get<double>() / edges[8.0]["tets"].get<double>();
  EXPECT_GT(ratio, 5.5);
  EXPECT_LT(ratio, 11.0);
  // A bad value is a usage error naming the option.
  const RunResult bad = cli("demo --size 16 -q -o " + (out / "bad").string() + " --edge-length-label 9:-1");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--edge-length-label '9:-1'"), std::string::npos) << bad.output;
  const RunResult off = cli("demo --size 16 -q -o " + (out / "off").string() + " --edge-length 5 --no-simplify");
  EXPECT_EQ(off.code, 2) << off.output;
  EXPECT_FALSE(fs::exists(out / "bad" / "report.json"));
  fs::remove_all(out);
}

// Repair gives back less of the smoothing for a surface-only run (1/16 first steps: junctions
// nearer the truth) than when tets follow (1/2: the thin junction wedges smaller steps keep make
// slivers; on the demo at 96, 1/4 doubled the tets under 10 degrees, 53 -> 97); an explicit
// --repair-first-step wins either way.
TEST(FeQuality, RepairStepFollowsTheJob) {
  const fs::path out = temp_dir("repair_step");
  ASSERT_EQ(cli("demo --size 48 -q -o " + (out / "tets").string()).code, 0);
  ASSERT_EQ(cli("demo --size 48 -q --no-tets -o " + (out / "surface").string()).code, 0);
  ASSERT_EQ(cli("demo --size 48 -q --repair-first-step 0.25 -o " + (out / "set").string()).code, 0);
  const json tets = read_json(out / "tets" / "report.json"), surface = read_json(out / "surface" / "report.json"),
             set = read_json(out / "set" / "report.json");
  ASSERT_TRUE(tets["surface"]["validation"].contains("repair")) << "the demo no longer folds: this tests nothing";
  EXPECT_DOUBLE_EQ(tets["surface"]["validation"]["repair"]["first_step"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(surface["surface"]["validation"]["repair"]["first_step"].get<double>(), 1.0 / 16);
  EXPECT_DOUBLE_EQ(set["surface"]["validation"]["repair"]["first_step"].get<double>(), 0.25);
  EXPECT_EQ(cli("demo --size 48 -q --repair-first-step 1.5 -o " + (out / "bad").string()).code == 0, false);
  fs::remove_all(out);
}

// The refinements of the smoothing (PipelineOptions::place_domain_junctions: auto, on without
// tets; contacts_follow_curves: off unless asked for), each of which can be set either way.
TEST(FeQuality, SmoothingRefinementsFollowTheJob) {
  const fs::path out = temp_dir("refinements");
  ASSERT_EQ(cli("demo --size 48 -q -o " + (out / "tets").string()).code, 0);
  ASSERT_EQ(cli("demo --size 48 -q --no-tets -o " + (out / "surface").string()).code, 0);
  ASSERT_EQ(cli("demo --size 48 -q --no-tets --contacts-follow-curves off --place-domain-junctions off -o " +
                (out / "paper").string())
                .code,
            0);
  ASSERT_EQ(cli("demo --size 48 -q --contacts-follow-curves on --place-domain-junctions on -o " +
                (out / "both").string())
                .code,
            0);
  const json tets = read_json(out / "tets" / "report.json"), surface = read_json(out / "surface" / "report.json"),
             paper = read_json(out / "paper" / "report.json"), both = read_json(out / "both" / "report.json");
  EXPECT_EQ(tets["surface"]["contacts_follow_curves"], false);
  EXPECT_EQ(surface["surface"]["contacts_follow_curves"], false);  // off unless asked for
  EXPECT_EQ(paper["surface"]["contacts_follow_curves"], false);
  EXPECT_EQ(both["surface"]["contacts_follow_curves"], true);
  EXPECT_FALSE(tets["surface"].contains("domain_junction_placement"));
  EXPECT_FALSE(paper["surface"].contains("domain_junction_placement"));
  // The demo's segments and vessel end on the liver's surface: curves of two materials and the
  // background, many of them placed (measured: 492 nodes, 0.21 voxel on average at 48^3).
  for (const json* r : {&surface, &both}) {
    ASSERT_TRUE((*r)["surface"].contains("domain_junction_placement"));
    EXPECT_GT((*r)["surface"]["domain_junction_placement"]["nodes_moved"].get<int>(), 50);
    EXPECT_GT((*r)["surface"]["domain_junction_placement"]["mean_offset_voxels"].get<double>(), 0.02);
    EXPECT_LT((*r)["surface"]["domain_junction_placement"]["mean_offset_voxels"].get<double>(), 0.5);
  }
  // The placement gives a different surface than the paper's lattice start.
  const auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_NE(bytes(out / "surface" / "surface.vtp"), bytes(out / "paper" / "surface.vtp"));
  EXPECT_NE(cli("demo --size 48 -q --contacts-follow-curves sometimes -o " + (out / "bad").string()).code, 0);
  EXPECT_NE(cli("demo --size 48 -q --place-domain-junctions maybe -o " + (out / "bad2").string()).code, 0);
  fs::remove_all(out);
}

TEST(FeQuality, SliverPassReducesBadTets) {
  const fs::path out = temp_dir("slivers");
  ASSERT_EQ(cli("demo --size 40 -q -o " + (out / "on").string()).code, 0);
  ASSERT_EQ(cli("demo --size 40 -q --no-sliver-pass -o " + (out / "off").string()).code, 0);
  const json on = dihedrals(out / "on" / "tets.vtu"), off = dihedrals(out / "off" / "tets.vtu");
  EXPECT_LT(on["under_10"].get<int>(), off["under_10"].get<int>());
  EXPECT_LE(on["under_5"].get<int>(), off["under_5"].get<int>());
  EXPECT_GE(on["min_dihedral_deg"].get<double>(), off["min_dihedral_deg"].get<double>());
  const json rep = read_json(out / "on" / "report.json");
  EXPECT_FALSE(rep["tets"]["sliver_pass"]["kept_input"].get<bool>());
  EXPECT_FALSE(read_json(out / "off" / "report.json")["tets"].contains("sliver_pass"));
  fs::remove_all(out);
}

// The edge flips and the vertex relaxation inside patches (meshing/patch_flips.h,
// meshing/patch_relaxation.h) take away the flat pairs and thin triangles TetGen fills with
// slivers: fewer tets outside 10-165 degrees, while every label's volume stays put. Measured
// with the library's 10 degree angle guard in the simplifier: the pipeline's 20 degrees leaves
// the 40^3 demo so few bad tets (7 without either pass) that the comparison says little.
TEST(FeQuality, PatchFlipsAndRelaxationReduceBadTets) {
  const fs::path out = temp_dir("flips");
  const std::string demo = "demo --size 40 -q --min-angle 10 ";
  ASSERT_EQ(cli(demo + "-o " + (out / "on").string()).code, 0);
  ASSERT_EQ(cli(demo + "--no-relax-vertices -o " + (out / "flips").string()).code, 0);
  ASSERT_EQ(cli(demo + "--no-flip-edges --no-relax-vertices -o " + (out / "off").string()).code, 0);
  const json on = dihedrals(out / "on" / "tets.vtu"), flips = dihedrals(out / "flips" / "tets.vtu"),
             off = dihedrals(out / "off" / "tets.vtu");
  EXPECT_LT(flips["outside_10_165"].get<int>(), off["outside_10_165"].get<int>());
  EXPECT_LT(on["outside_10_165"].get<int>(), flips["outside_10_165"].get<int>());
  EXPECT_LT(on["under_10"].get<int>(), off["under_10"].get<int>());
  const json rep = read_json(out / "on" / "report.json"), rep_off = read_json(out / "off" / "report.json");
  const json& f = rep["surface"]["edge_flips"];
  EXPECT_GT(f["flips"].get<int>(), 0);
  EXPECT_GE(f["min_angle_deg_after"].get<double>(), f["min_angle_deg_before"].get<double>());
  const json& r = rep["surface"]["vertex_relaxation"];
  EXPECT_GT(r["moves"].get<int>(), 0);
  EXPECT_TRUE(r["volume_correction"]["applied"].get<bool>());
  EXPECT_LT(r["worst_volume_change_percent"].get<double>(), 0.05);
  // The tets' label volumes agree with the run without the passes to 0.05%.
  std::map<int, double> off_volume;
  for (const json& l : rep_off["tets"]["per_label"]) off_volume[l["label"].get<int>()] = l["volume_mm3"].get<double>();
  for (const json& l : rep["tets"]["per_label"])
    EXPECT_NEAR(l["volume_mm3"].get<double>(), off_volume.at(l["label"].get<int>()), 5e-4 * l["volume_mm3"].get<double>());
  EXPECT_FALSE(rep_off["surface"].contains("edge_flips"));
  EXPECT_FALSE(rep_off["surface"].contains("vertex_relaxation"));
  fs::remove_all(out);
}

// The wedge opening (meshing/wedge_opening.h) widens the narrow wedges where the demo's vessel
// meets the cut planes at a grazing angle: the narrowest wedge on the final surface and the
// worst tet get better (at 40^3: 2.3 -> 16.7 degrees and 1.6 -> 5.0 degrees), no vertex moves
// farther than allowed, and every label keeps its volume. Without the surface moves after the
// sliver pass, which reach 10.7 and 11.3 degrees from either surface at this size.
TEST(FeQuality, WedgeOpeningWidensNarrowWedges) {
  const fs::path out = temp_dir("wedges");
  ASSERT_EQ(cli("demo --size 40 -q --no-move-surface-vertices -o " + (out / "on").string()).code, 0);
  ASSERT_EQ(cli("demo --size 40 -q --no-move-surface-vertices --open-wedges-deg 0 -o " + (out / "off").string()).code, 0);
  const json on = dihedrals(out / "on" / "tets.vtu"), off = dihedrals(out / "off" / "tets.vtu");
  EXPECT_GT(on["min_dihedral_deg"].get<double>(), off["min_dihedral_deg"].get<double>() + 1);
  EXPECT_LE(on["under_5"].get<int>(), off["under_5"].get<int>());
  const json rep = read_json(out / "on" / "report.json"), rep_off = read_json(out / "off" / "report.json");
  const json& w = rep["surface"]["wedge_opening"];
  EXPECT_GT(w["moves"].get<int>(), 0);
  EXPECT_LT(w["narrow_after"].get<int>(), w["narrow_before"].get<int>());
  EXPECT_GT(w["min_wedge_deg_after"].get<double>(), w["min_wedge_deg_before"].get<double>());
  EXPECT_LE(w["largest_move_mm"].get<double>(), w["max_move_mm"].get<double>() + 1e-12);
  EXPECT_FALSE(rep_off["surface"].contains("wedge_opening"));
  const double narrowest_on = rep["quality"]["surface"]["narrowest_wedges"][0]["angle_deg"].get<double>();
  const double narrowest_off = rep_off["quality"]["surface"]["narrowest_wedges"][0]["angle_deg"].get<double>();
  EXPECT_GT(narrowest_on, narrowest_off + 5);
  std::map<int, double> off_volume;
  for (const json& l : rep_off["tets"]["per_label"]) off_volume[l["label"].get<int>()] = l["volume_mm3"].get<double>();
  for (const json& l : rep["tets"]["per_label"])
    EXPECT_NEAR(l["volume_mm3"].get<double>(), off_volume.at(l["label"].get<int>()), 5e-4 * l["volume_mm3"].get<double>());
  fs::remove_all(out);
}

// The simplifier loses volume along junction curves, and its angle guard refuses many of the
// placements that keep it: on the 24^3 demo the vessel (two voxels across) loses a quarter of
// its volume. The volume correction after the surface passes gives back what simplification
// took, piece by piece: every label ends at its volume from before simplification.
TEST(FeQuality, SimplificationVolumeIsRestoredPerLabel) {
  const fs::path out = temp_dir("restore");
  ASSERT_EQ(cli("demo --size 24 -q --no-tets -o " + (out / "on").string()).code, 0);
  ASSERT_EQ(cli("demo --size 24 -q --no-tets --no-relax-vertices --open-wedges-deg 0 -o " + (out / "off").string()).code, 0);
  auto change = [](const json& l) { return l["final_mm3"].get<double>() / l["repaired_mm3"].get<double>() - 1; };
  const json on = read_json(out / "on" / "report.json"), off = read_json(out / "off" / "report.json");
  double worst_off = 0;
  for (const json& l : off["surface"]["volume_per_label"]) worst_off = std::max(worst_off, std::abs(change(l)));
  EXPECT_GT(worst_off, 0.05);  // what the correction has to give back (the vessel: -25%)
  for (const json& l : on["surface"]["volume_per_label"]) {
    EXPECT_LT(std::abs(change(l)), 1e-4) << l.dump();
    if (l["label"].get<int>() == 9)  // the vessel, against its voxels
      EXPECT_LT(std::abs(l["final_mm3"].get<double>() / l["voxel_mm3"].get<double>() - 1), 0.01) << l.dump();
  }
  const json& c = on["surface"]["vertex_relaxation"]["volume_correction"];
  EXPECT_TRUE(c["applied"].get<bool>());
  EXPECT_TRUE(c["restores_simplification_volume"].get<bool>());
  EXPECT_LT(on["surface"]["vertex_relaxation"]["worst_volume_change_percent"].get<double>(), 0.01);
  fs::remove_all(out);
}

// --resolve-contacts on a real MR segmentation whose regions touch along voxel edges and at
// corners (158 contacts): the raw surface then has no frozen vertex, report.json lists every
// change, the labels' tet volumes (numpy, from tets.vtu) are the voxels as changed, and the tets
// are no worse than without the option (on this file: smallest dihedral 0.27 -> 5.7 degrees).
TEST(FeQuality, ResolvedContactsLeaveNoFrozenVertexAndListTheirChanges) {
  const fs::path out = temp_dir("contacts");
  const std::string in = std::string(LABELMESH_TEST_DATA_DIR) + "/totalseg_example_seg_mr.nii.gz";
  ASSERT_TRUE(mesh_off_and_on(out, in, "vtu", "", "--resolve-contacts"));
  const json off = read_json(out / "off" / "report.json"), on = read_json(out / "on" / "report.json");
  EXPECT_FALSE(off.contains("contacts"));
  EXPECT_GT(off["surface"]["raw"]["node_classes"]["frozen"].get<int>(), 0);
  EXPECT_EQ(on["surface"]["raw"]["node_classes"]["frozen"].get<int>(), 0);
  const json& c = on["contacts"];
  EXPECT_GT(c["contacts_before"].get<int>(), 0);
  EXPECT_EQ(c["contacts_after"].get<int>(), 0);
  // By default no one-voxel structure is changed, and the agreement finds every input component.
  EXPECT_TRUE(c["keep_lone_voxels"].get<bool>());
  EXPECT_EQ(on["agreement"]["summary"]["lost_components"].get<int>(), 0);
  const auto changed = c["voxels_changed"].get<std::int64_t>();
  ASSERT_GT(changed, 0);
  ASSERT_LE(changed, 200);  // all listed
  EXPECT_EQ(c["changes"].size(), static_cast<std::size_t>(changed));
  std::map<int, std::int64_t> net;
  for (const json& ch : c["changes"]) {
    EXPECT_NE(ch["from"], ch["to"]);
    --net[ch["from"].get<int>()];
    ++net[ch["to"].get<int>()];
  }
  for (const json& l : c["voxel_change_per_label"]) EXPECT_EQ(net[l["label"].get<int>()], l["voxels"].get<std::int64_t>());
  // Each label's tets fill its voxels as changed (to the pipeline's volume tolerances).
  const json ind = dihedrals(out / "on" / "tets.vtu");
  const json off_ind = dihedrals(out / "off" / "tets.vtu");
  const json meshio = script("io/check_tets.py", "vtu-meshio " + (out / "on" / "tets.vtu").string());
  for (const json& l : on["input"]["labels"]) {
    const int label = l["label"].get<int>();
    if (label == 0 || l["voxels"].get<std::int64_t>() < 1000) continue;
    const double voxel_mm3 = l["volume_mm3"].get<double>() / l["voxels"].get<double>();
    const double expected = (l["voxels"].get<double>() + static_cast<double>(net[label])) * voxel_mm3;
    const double got = meshio["volume_per_label"][std::to_string(label)].get<double>();
    EXPECT_NEAR(got, expected, 0.005 * expected) << "label " << label;
  }
  EXPECT_GE(ind["min_dihedral_deg"].get<double>(), off_ind["min_dihedral_deg"].get<double>());
  EXPECT_LE(ind["under_5"].get<int>(), off_ind["under_5"].get<int>());
  fs::remove_all(out);
}

// --split-encroached-rounds on the demo (96): the kept round leaves fewer tets outside 10-165
// degrees and no worse a worst angle (computed from tets.vtu with numpy), the tets still conform
// to surface.vtp face for face, and each label's tet volume is what it was without the splits
// (they do not move the surface). With the wedge target at 30 degrees (the default before 45):
// at 45 the demo has 2 bad tets left and no round improves on them (the option is off by default
// for that reason, README "Defaults"). Both without the surface moves that follow the splits.
TEST(FeQuality, SplittingEncroachedEdgesImprovesTheDemosWorstTets) {
  const fs::path out = temp_dir("encroached");
  ASSERT_EQ(cli("demo -q --open-wedges-deg 30 --no-move-surface-vertices --formats vtu -o " + (out / "off").string()).code, 0);
  const RunResult r = cli("demo -q --open-wedges-deg 30 --no-move-surface-vertices --formats vtp,vtu --split-encroached-rounds 3 -o " +
                          (out / "on").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json on = read_json(out / "on" / "report.json");
  const json& se = on["tets"]["split_encroached"];
  ASSERT_GT(se["kept_round"].get<int>(), 0) << se.dump();
  EXPECT_LT(se["bad_tets_after"].get<int>(), se["bad_tets_before"].get<int>());
  const json a = dihedrals(out / "off" / "tets.vtu"), b = dihedrals(out / "on" / "tets.vtu");
  EXPECT_LT(b["outside_10_165"].get<int>(), a["outside_10_165"].get<int>());
  EXPECT_EQ(b["outside_10_165"].get<int>(), se["bad_tets_after"].get<int>());
  const double worst_a = worst_angle(a);
  const double worst_b = worst_angle(b);
  EXPECT_GE(worst_b, worst_a - 1e-9);
  const json c = script("io/check_tets.py", "conform " + (out / "on" / "tets.vtu").string() + " " + (out / "on" / "surface.vtp").string());
  ASSERT_TRUE(c["ok"].get<bool>()) << c.dump();
  EXPECT_EQ(c["faces_not_on_surface"].get<int>(), 0);
  EXPECT_EQ(c["surface_triangles_not_faces"].get<int>(), 0);
  EXPECT_EQ(c["surface_triangles"].get<std::int64_t>(), on["surface"]["triangles"].get<std::int64_t>());
  const json va = script("io/check_tets.py", "vtu-meshio " + (out / "off" / "tets.vtu").string());
  const json vb = script("io/check_tets.py", "vtu-meshio " + (out / "on" / "tets.vtu").string());
  for (const auto& [label, v] : va["volume_per_label"].items())
    EXPECT_NEAR(vb["volume_per_label"][label].get<double>(), v.get<double>(), 1e-6 * v.get<double>()) << "label " << label;
  fs::remove_all(out);
}

// Surface moves (on by default) on the demo (96): its two tets under 10 degrees have all four
// vertices on the surface, between materials. Moving free vertices along the surface meets issue
// 9's demo targets (computed from tets.vtu with numpy: at least 10 degrees, at most 165, none
// under 5), no worse a worst angle than without; the tets still conform to surface.vtp face for
// face, the triangle count is the same, and each label's tet volume stays within 0.01% of what
// it was (the vertices stay on the surface).
TEST(FeQuality, MovingSurfaceVerticesMeetsTheDemosTargets) {
  const fs::path out = temp_dir("surface_moves");
  ASSERT_EQ(cli("demo -q --formats vtp,vtu --no-move-surface-vertices -o " + (out / "off").string()).code, 0);
  const RunResult r = cli("demo -q --formats vtp,vtu -o " + (out / "on").string());  // on by default
  ASSERT_EQ(r.code, 0) << r.output;
  const json off = read_json(out / "off" / "report.json"), on = read_json(out / "on" / "report.json");
  const json& mv = on["tets"]["surface_vertex_moves"];
  EXPECT_GT(mv["vertices_moved"].get<int>(), 0) << mv.dump();
  EXPECT_FALSE(off["tets"].contains("surface_vertex_moves"));
  const json a = dihedrals(out / "off" / "tets.vtu"), b = dihedrals(out / "on" / "tets.vtu");
  EXPECT_GT(a["under_10"].get<int>(), 0);  // else the case shows nothing
  EXPECT_GE(b["min_dihedral_deg"].get<double>(), 10.0);
  EXPECT_LE(b["max_dihedral_deg"].get<double>(), 165.0);
  EXPECT_EQ(b["under_5"].get<int>(), 0);
  EXPECT_EQ(b["outside_10_165"].get<int>(), mv["bad_tets_after"].get<int>());
  const double worst_a = worst_angle(a);
  const double worst_b = worst_angle(b);
  EXPECT_GT(worst_b, worst_a);
  const json c = script("io/check_tets.py", "conform " + (out / "on" / "tets.vtu").string() + " " + (out / "on" / "surface.vtp").string());
  ASSERT_TRUE(c["ok"].get<bool>()) << c.dump();
  EXPECT_EQ(c["faces_not_on_surface"].get<int>(), 0);
  EXPECT_EQ(c["surface_triangles_not_faces"].get<int>(), 0);
  EXPECT_EQ(c["surface_triangles"].get<std::int64_t>(), off["surface"]["triangles"].get<std::int64_t>());
  const json va = script("io/check_tets.py", "vtu-meshio " + (out / "off" / "tets.vtu").string());
  const json vb = script("io/check_tets.py", "vtu-meshio " + (out / "on" / "tets.vtu").string());
  ASSERT_EQ(va["tets"].get<std::int64_t>(), vb["tets"].get<std::int64_t>());
  for (const auto& [label, v] : va["volume_per_label"].items())
    EXPECT_NEAR(vb["volume_per_label"][label].get<double>(), v.get<double>(), 1e-4 * v.get<double>()) << "label " << label;
  fs::remove_all(out);
}

// Surface moves on a real MR segmentation, whose bad tets lie mostly on its outer surface: there
// vertices on the background move too, each move checked for crossings. Against a run without
// moves (numpy, from tets.vtu): fewer tets outside 10-165 degrees and a better worst angle; the
// tets conform to surface.vtp face for face, the re-check of every moved triangle against the
// whole surface finds no crossing, and each label's tet volume stays within 0.01%.
TEST(FeQuality, SurfaceMovesOnTheBackgroundOfARealSegmentation) {
  const fs::path out = temp_dir("surface_moves_mr");
  const std::string in = std::string(LABELMESH_TEST_DATA_DIR) + "/totalseg_example_seg_mr.nii.gz";
  ASSERT_TRUE(mesh_off_and_on(out, in, "vtp,vtu", "--no-move-surface-vertices", ""));
  const json on = read_json(out / "on" / "report.json");
  const json& mv = on["tets"]["surface_vertex_moves"];
  EXPECT_GT(mv["background_vertices_moved"].get<int>(), 0) << mv.dump();
  EXPECT_EQ(mv["crossing_pairs_after"].get<int>(), 0) << mv.dump();
  const json a = dihedrals(out / "off" / "tets.vtu"), b = dihedrals(out / "on" / "tets.vtu");
  EXPECT_LT(b["outside_10_165"].get<int>(), a["outside_10_165"].get<int>());
  EXPECT_EQ(b["outside_10_165"].get<int>(), mv["bad_tets_after"].get<int>());
  const double worst_a = worst_angle(a);
  const double worst_b = worst_angle(b);
  EXPECT_GT(worst_b, worst_a);
  const json c = script("io/check_tets.py", "conform " + (out / "on" / "tets.vtu").string() + " " + (out / "on" / "surface.vtp").string());
  ASSERT_TRUE(c["ok"].get<bool>()) << c.dump();
  const json va = script("io/check_tets.py", "vtu-meshio " + (out / "off" / "tets.vtu").string());
  const json vb = script("io/check_tets.py", "vtu-meshio " + (out / "on" / "tets.vtu").string());
  for (const auto& [label, v] : va["volume_per_label"].items())
    EXPECT_NEAR(vb["volume_per_label"][label].get<double>(), v.get<double>(), 1e-4 * v.get<double>()) << "label " << label;
  fs::remove_all(out);
}

// The lone-voxel rule is plumbing here (its effect is tested in ContactResolution.*, and the
// demo's 61 contacts involve no lone voxel): report.json and report.html say which rule held.
TEST(FeQuality, LoneVoxelRuleIsAnOptionAndReported) {
  const fs::path out = temp_dir("lone");
  ASSERT_EQ(cli("demo --size 40 -q --no-tets --resolve-contacts -o " + (out / "keep").string()).code, 0);
  ASSERT_EQ(cli("demo --size 40 -q --no-tets --resolve-contacts --contacts-remove-lone-voxels -o " + (out / "remove").string()).code, 0);
  const json keep = read_json(out / "keep" / "report.json"), remove = read_json(out / "remove" / "report.json");
  EXPECT_TRUE(keep["contacts"]["keep_lone_voxels"].get<bool>());
  EXPECT_FALSE(remove["contacts"]["keep_lone_voxels"].get<bool>());
  EXPECT_GT(keep["contacts"]["contacts_before"].get<int>(), 0);
  std::ifstream html(out / "remove" / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("one-voxel structures could be removed"), std::string::npos);
  fs::remove_all(out);
}

// report.json surface.hausdorff_to_smoothed measures the surface the tets are built on (after
// simplification, flips, relaxation, wedge opening, volume restore and vertex separation)
// against the smoothed one: issue 9's bound of half a voxel holds on the demo at 48^3 (0.43;
// at 32^3, 6.25 mm voxels, 0.41, where the simplification alone took it to 0.70 before its
// deviation bound); without simplification
// the patch passes alone still move it (less), and with every pass off there is nothing to
// measure. report.html grades it.
TEST(FeQuality, FinalSurfaceIsMeasuredAgainstTheSmoothedOne) {
  const fs::path out = temp_dir("hausdorff");
  ASSERT_EQ(cli("demo --size 48 -q --no-tets -o " + (out / "all").string()).code, 0);
  ASSERT_EQ(cli("demo --size 48 -q --no-tets --no-simplify -o " + (out / "nosimp").string()).code, 0);
  ASSERT_EQ(cli("demo --size 48 -q --no-tets --no-simplify --no-flip-edges --no-relax-vertices --open-wedges-deg 0 -o " +
                (out / "none").string()).code, 0);
  const json all = read_json(out / "all" / "report.json"), nosimp = read_json(out / "nosimp" / "report.json"),
             none = read_json(out / "none" / "report.json");
  const json& h = all["surface"]["hausdorff_to_smoothed"];
  EXPECT_GT(h["voxels"].get<double>(), 0);
  EXPECT_LT(h["voxels"].get<double>(), 0.5);
  EXPECT_NEAR(h["mm"].get<double>(), std::max(h["smoothed_to_final_mm"].get<double>(), h["final_to_smoothed_mm"].get<double>()), 1e-12);
  const json& hn = nosimp["surface"]["hausdorff_to_smoothed"];
  EXPECT_GT(hn["voxels"].get<double>(), 0);
  EXPECT_LT(hn["voxels"].get<double>(), h["voxels"].get<double>());
  EXPECT_FALSE(none["surface"].contains("hausdorff_to_smoothed"));
  EXPECT_FALSE(all["simplification"].contains("hausdorff_mm"));  // moved: it measured the surface before the passes
  std::ifstream html(out / "all" / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("Distance to the smoothed surface (Hausdorff)"), std::string::npos);
  // Where the largest distance is (a sample of the surface that gives it; distance_test.cpp checks it is at that distance).
  ASSERT_EQ(h["smoothed_to_final_at_lps_mm"].size(), 3u);
  ASSERT_EQ(h["final_to_smoothed_at_lps_mm"].size(), 3u);
  EXPECT_NE(page.find(") mm LPS, a point of the"), std::string::npos);
  EXPECT_TRUE(all["surface"].contains("deviation_restore"));
  EXPECT_GT(all["simplification"]["max_deviation_mm"].get<double>(), 0);
  fs::remove_all(out);
}

// When TetGen fails on the surface the flips and the relaxation made (TetGen 1.5 aborts on some
// exactly degenerate point sets), and fails again with -Y/2, the run falls back to the surface
// from before them; when it fails on that too, the run fails cleanly with exit 5 and
// report.failed.json.
TEST(FeQuality, TetgenFailureAfterRemeshingFallsBackToTheSurfaceBefore) {
  const fs::path out = temp_dir("fallback");
  const RunResult once = run_command("LABELMESH_TEST_TETGEN_ABORTS=twice " + std::string(LABELMESH_CLI) +
                                     " demo --size 24 -q -o " + (out / "once").string());
  ASSERT_EQ(once.code, 0) << once.output;
  const json rep = read_json(out / "once" / "report.json");
  ASSERT_TRUE(rep["surface"].contains("remesh_fallback")) << rep["surface"].dump();
  EXPECT_NE(rep["surface"]["remesh_fallback"]["reason"].get<std::string>().find("aborted"), std::string::npos);
  EXPECT_FALSE(rep["surface"].contains("edge_flips"));
  EXPECT_FALSE(rep["surface"].contains("wedge_opening"));
  EXPECT_GT(rep["tets"]["count"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(out / "once" / "tets.vtu"));
  // The fallback surface is the one written and the one the tets fill.
  for (const json& l : rep["tets"]["per_label"])
    EXPECT_NEAR(l["volume_mm3"].get<double>(), l["surface_volume_mm3"].get<double>(), 1e-9 * l["surface_volume_mm3"].get<double>());
  // One abort only: the retry with -Y/2 meshes the remeshed surface, no fallback.
  const RunResult retried = run_command("LABELMESH_TEST_TETGEN_ABORTS=once " + std::string(LABELMESH_CLI) +
                                        " demo --size 24 -q -o " + (out / "retried").string());
  ASSERT_EQ(retried.code, 0) << retried.output;
  const json rr = read_json(out / "retried" / "report.json");
  EXPECT_FALSE(rr["surface"].contains("remesh_fallback"));
  EXPECT_EQ(rr["tets"]["tetgen_steiner_rule_retries"].get<int>(), 1);
  EXPECT_EQ(rep["tets"]["tetgen_steiner_rule_retries"].get<int>(), 0);  // the fallback's own run went through
  // Tets that do not keep every surface triangle (TetGen says nothing then): once, the -Y/2 run
  // conforms; twice, the fallback surface is meshed instead. Never a non-conforming mesh.
  const RunResult dropped = run_command("LABELMESH_TEST_TETGEN_DROPS_FACE=once " + std::string(LABELMESH_CLI) +
                                        " demo --size 24 -q -o " + (out / "dropped").string());
  ASSERT_EQ(dropped.code, 0) << dropped.output;
  const json rd = read_json(out / "dropped" / "report.json");
  EXPECT_FALSE(rd["surface"].contains("remesh_fallback"));
  EXPECT_EQ(rd["tets"]["tetgen_nonconforming_retries"].get<int>(), 1);
  EXPECT_EQ(rd["tets"]["tetgen_steiner_rule_retries"].get<int>(), 1);
  EXPECT_FALSE(rd["tets"]["sliver_pass"].contains("note") &&
               rd["tets"]["sliver_pass"]["note"].get<std::string>().find("do not conform") != std::string::npos);
  const RunResult dropped_twice = run_command("LABELMESH_TEST_TETGEN_DROPS_FACE=twice " + std::string(LABELMESH_CLI) +
                                              " demo --size 24 -q -o " + (out / "dropped_twice").string());
  ASSERT_EQ(dropped_twice.code, 0) << dropped_twice.output;
  const json rd2 = read_json(out / "dropped_twice" / "report.json");
  ASSERT_TRUE(rd2["surface"].contains("remesh_fallback")) << rd2["surface"].dump();
  EXPECT_NE(rd2["surface"]["remesh_fallback"]["reason"].get<std::string>().find("did not keep the surface"), std::string::npos);
  EXPECT_EQ(rd2["tets"]["tetgen_nonconforming_retries"].get<int>(), 0);
  const RunResult always = run_command("LABELMESH_TEST_TETGEN_ABORTS=1 " + std::string(LABELMESH_CLI) +
                                       " demo --size 24 -q -o " + (out / "always").string());
  EXPECT_EQ(always.code, 5) << always.output;
  EXPECT_NE(always.output.find("aborted"), std::string::npos) << always.output;
  EXPECT_FALSE(fs::exists(out / "always" / "tets.vtu"));
  EXPECT_TRUE(fs::exists(out / "always" / "report.failed.json"));
  fs::remove_all(out);
}

TEST(FeQuality, RequireMinDihedralFailsWithExit5AndListsBadTets) {
  const fs::path out = temp_dir("require");
  const RunResult r = cli("demo --size 24 -q -o " + out.string() + " --require-min-dihedral 60");
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("required"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "tets.vtu"));
  EXPECT_FALSE(fs::exists(out / "report.json"));
  ASSERT_TRUE(fs::exists(out / "report.failed.json"));
  const json f = read_json(out / "report.failed.json");
  ASSERT_TRUE(f.contains("quality"));
  EXPECT_GT(f["quality"]["bad_tets"].size(), 0u);
  // A bound the mesh meets passes.
  const RunResult ok = cli("demo --size 24 -q -o " + (out / "ok").string() + " --require-min-dihedral 0.01");
  EXPECT_EQ(ok.code, 0) << ok.output;
  fs::remove_all(out);
}

TEST(FeQuality, LiverFePresetOnThePhantomReportsItsTargetAndSolves) {
  const fs::path out = temp_dir("liverfe");
  const RunResult r = cli("demo --size 32 -q -o " + out.string() + " --preset liver-fe");
  ASSERT_EQ(r.code, 0) << r.output;
  const json rep = read_json(out / "report.json");
  const json ind = dihedrals(out / "tets.vtu");
  expect_quality_section(rep, ind);
  // The preset's promise (dihedral angles >= 12 degrees) is the report's target: every tet that
  // misses it is counted, as the independent computation finds them.
  EXPECT_EQ(rep["quality"]["targets"]["min_dihedral_deg"].get<double>(), 12.0);
  const json ind12 = script("io/check_tets.py", "dihedral " + (out / "tets.vtu").string() + " 12 165");
  EXPECT_EQ(rep["quality"]["bad_tets_total"], ind12["outside"]);
  expect_ccx_solves(out / "tets.inp", out / "ccx");
  fs::remove_all(out);
}

}  // namespace
