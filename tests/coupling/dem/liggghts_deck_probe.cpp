// liggghts_deck_probe DECK LOG [NAME=VALUE...]: starts a LiggghtsEngine on DECK with the given
// variables, runs no step, prints the particles it holds and exits 0. A deck checkDeck refuses
// exits 2 with the message; a deck LIGGGHTS itself stops on ends the process inside LIGGGHTS
// (status 1, its ERROR line on stderr). For the ctests liggghts.deck_*.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "liggghts_engine.h"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, status = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (argc < 3) {
    if (rank == 0) std::fprintf(stderr, "usage: liggghts_deck_probe DECK LOG [NAME=VALUE...]\n");
    MPI_Finalize();
    return 2;
  }
  try {
    lbdem::coupling::LiggghtsSetup setup;
    setup.deck = argv[1];
    setup.logFile = argv[2];
    for (int k = 3; k < argc; ++k) {
      const std::string a = argv[k];
      const auto eq = a.find('=');
      if (eq == std::string::npos) throw std::invalid_argument(a + ": expected NAME=VALUE");
      setup.variables.emplace_back(a.substr(0, eq), std::stod(a.substr(eq + 1)));
    }
    lbdem::coupling::LiggghtsEngine engine(MPI_COMM_WORLD, setup);
    long owned = 0;
    for (const auto& p : engine.particles()) owned += p.ghost ? 0 : 1;
    MPI_Allreduce(MPI_IN_PLACE, &owned, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    if (rank == 0) std::printf("liggghts_deck_probe: %s: %ld particles\n", argv[1], owned);
  } catch (const std::exception& e) {
    if (rank == 0) std::fprintf(stderr, "lbdem: %s\n", e.what());
    status = 2;
  }
  MPI_Finalize();
  return status;
}
