#include "verification/cli.hpp"
namespace ibdem::cli {
int main(int, char**) { return 0; }
}
