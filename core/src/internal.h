/* The core's whole internal interface, for the programs built on it (the CLI, the tests,
 * the benchmarks, the fuzzers): run/run.h and the layers below it. Files of core/src
 * include their own layer's header instead (base/base.h says which layer needs which).
 * Not installed; plugins see only include/vmflow. */
#ifndef VMFLOW_INTERNAL_H
#define VMFLOW_INTERNAL_H

#include "run/run.h"

#endif
