// The baseline of benchmarks/compile_time: a translation unit that includes <Eigen/Dense> alone.
#include <Eigen/Dense>

int main() { return 0; }
