#pragma once
namespace ibdem::cli {
int main(int argc, char** argv);
}
