#pragma once
// verification/app: the `ibdem` command line (run, verify, tune, collect, run-plan, schema) over
// run/ and suite/; nothing here knows a benchmark or a physical model.
namespace ibdem::cli {
int main(int argc, char** argv);
}
