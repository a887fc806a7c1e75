// Built against the installed package: two antipodal point contacts on a
// unit sphere give a grasp map of rank 5 (torsion about the axis is missing).
#include <grasplmi/grasp.hpp>
#include <iostream>

int main() {
  using namespace grasplmi;
  Contact a, b;
  a.mu = b.mu = 0.5;
  a.position = Vec3(1, 0, 0);
  a.frame = frame_from_normal(Vec3(-1, 0, 0));
  b.position = Vec3(-1, 0, 0);
  b.frame = frame_from_normal(Vec3(1, 0, 0));
  const GraspMapAnalysis g = analyze_grasp_map(grasp_map({a, b}));
  std::cout << "rank " << g.rank << "\n";
  return g.rank == 5 ? 0 : 1;
}
