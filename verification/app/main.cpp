#include "verification/app/cli.hpp"

int main(int argc, char** argv) { return ibdem::cli::main(argc, argv); }
