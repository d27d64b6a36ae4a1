// §3.2 of Tsujimoto et al. 2025: carbonyl-iron particles in still oil between two permanent
// magnets form chains along the field. `paper_chain_formation --help` lists the flags.
#include "paper_scene.hpp"

int main(int argc, char** argv) { return paper::main(argc, argv, paper::Scene::chain_formation); }
