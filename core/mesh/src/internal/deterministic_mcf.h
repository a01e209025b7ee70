#pragma once
// CGAL 5.5's Mean_curvature_flow_skeletonization, made independent of heap addresses.
//
// Its meso-skeleton is a Polyhedron_3 whose edge descriptors compare by halfedge pointer, and
// collapse_short_edges() takes edges from a std::set<edge_descriptor> in that order: the
// skeleton then depends on where the allocator put the halfedges (earlier allocations, the
// binary's layout, the thread's arena). Here the skeletoniser gets a traits class of evbatch's
// own, so its Polyhedron_3 (and edge descriptor) types are evbatch's, and std::less of that edge
// descriptor orders by the smaller id of the edge's two halfedges. The algorithm numbers all
// halfedges when it starts and again before every split pass (compute_incident_angle), and
// collapses only remove halfedges, so at every collapse pass the ids are distinct and in
// iteration (list) order: a strict order that is the same in every process.
//
// This relies on CGAL internals (the meso-skeleton's items, HDS_edge, the renumbering);
// ExtractSkeleton.DeterministicAcrossHeapLayouts pins the result, so a CGAL upgrade that breaks
// it fails there. Only extract_skeleton.cpp may include this header.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <functional>

namespace evbatch::mesh::internal {

// Epick under another name: only the type identity matters.
struct DeterministicMcfTraits : CGAL::Exact_predicates_inexact_constructions_kernel {};

using McfInputMesh = CGAL::Surface_mesh<DeterministicMcfTraits::Point_3>;  // == SurfaceMesh
using Skeletonization =
    CGAL::Mean_curvature_flow_skeletonization<McfInputMesh, DeterministicMcfTraits>;
using MesoSkeleton = Skeletonization::Meso_skeleton;
using MesoEdge = boost::graph_traits<MesoSkeleton>::edge_descriptor;

}  // namespace evbatch::mesh::internal

template <>
struct std::less<evbatch::mesh::internal::MesoEdge> {
  bool operator()(const evbatch::mesh::internal::MesoEdge& a,
                  const evbatch::mesh::internal::MesoEdge& b) const {
    return key(a) < key(b);
  }
  static std::size_t key(const evbatch::mesh::internal::MesoEdge& e) {
    return std::min(e.halfedge()->id(), e.halfedge()->opposite()->id());
  }
};
