// Writers for the labelled tet mesh (TetMesh). Each writes plain to the given path and returns
// IoError "<path>: <reason>" on failure, or InvalidInput when the mesh is inconsistent (array
// sizes, vertex ids out of range, a tet label <= 0, a face shared by more than two tets).
// Tets must be positively oriented (vertex 3 on the side the normal of (0, 1, 2) points to); all
// formats below use that same node order, so tets are written as given.
//
// Interfaces. Formats that carry surfaces (msh, medit, tetgen, abaqus, febio) derive them from
// the tet mesh itself: faces shared by two tets of different labels, and boundary faces (label
// vs 0 = background). An interface is a label pair (a, b) in the convention of types.h (a < b,
// or b = 0); its triangles are oriented outward of a. Interfaces are numbered k = 0, 1, ... in
// ascending pair order, and interface k gets the tag  T_k = (largest tet label + 1) + k  (or 1 + k
// if that would not fit an int32). This tag is the Gmsh physical surface tag, the Medit triangle
// ref and the TetGen face marker, so surface tags never collide with label tags.
//
// Names: a label's name comes from `table` ("label_<value>" if unnamed; 0 is "background").
// Set/element-block names are sanitised ([A-Za-z0-9_], starting with a letter, unique); an
// interface is named "<name a>|<name b>" in Gmsh and "<sanitised a>__<sanitised b>" elsewhere.
#pragma once

#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io {

// VTK XML UnstructuredGrid (raw appended binary, header_type UInt64): Float64 points,
// VTK_TETRA (10) cells, cell data `material` Int32 = tets.labels, in input order.
Status write_tets_vtu(const std::string& path, const TetMesh& tets, const LabelTable& table);

// Gmsh MSH 4.1 ASCII. $PhysicalNames: (3, label, name) per label and (2, T_k, "a|b") per
// interface. $Entities: volume entity i+1 per label (physical tag = label, bounded by its
// interfaces, signed by orientation), surface entity k+1 per interface (physical tag T_k).
// $Nodes: one block, node tag = point index + 1. $Elements: type 4 tets per volume entity with
// element tag = tet index + 1, then type 2 triangles per surface entity (tags after the tets).
Status write_tets_msh(const std::string& path, const TetMesh& tets, const LabelTable& table);

// Medit ASCII .mesh (MeshVersionFormatted 2): Vertices (ref 0), Tetrahedra (ref = label),
// Triangles (ref = T_k). 1-based.
Status write_tets_medit(const std::string& path, const TetMesh& tets, const LabelTable& table);

// Abaqus .inp: *NODE; one *ELEMENT, TYPE=C3D4, ELSET=<sanitised label name> per label (element id
// = tet index + 1); one *NSET per interface, NSET=<a>__<b>, listing its nodes.
Status write_tets_abaqus(const std::string& path, const TetMesh& tets, const LabelTable& table);

// FEBio 3.0 .feb: <Material> (one placeholder neo-Hookean material per label, to be replaced),
// <Mesh> with <Nodes>, one <Elements type="tet4" name=<label>> per label (element ids 1..n in
// label order), one <Surface name="<a>__<b>"> of tri3 per interface; <MeshDomains> with one
// <SolidDomain name=<label> mat=<label>> per label.
Status write_tets_febio(const std::string& path, const TetMesh& tets, const LabelTable& table);

// TetGen files base_path.node (1-based, no attributes), base_path.ele (4 nodes + region
// attribute = label) and base_path.face (interface triangles, boundary marker = T_k).
Status write_tets_tetgen(const std::string& base_path, const TetMesh& tets,
                         const LabelTable& table);

}  // namespace labelmesh::io
