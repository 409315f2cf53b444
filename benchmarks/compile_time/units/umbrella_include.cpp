// benchmarks/compile_time: the cost of including everything powdem has (powdem/powdem.hpp).
#include <powdem/powdem.hpp>

int main() { return 0; }
