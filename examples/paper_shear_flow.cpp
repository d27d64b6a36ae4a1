// §3.3 of Tsujimoto et al. 2025: the same suspension while the upper wall moves in +x at
// 0.1 m/s, with the Couette flow it drives; chains tilt and the field raises the shear stress.
// `paper_shear_flow --help` lists the flags.
#include "paper_scene.hpp"

int main(int argc, char** argv) { return paper::main(argc, argv, paper::Scene::shear_flow); }
