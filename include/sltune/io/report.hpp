// Forwarding header: the reports now live in tune_report.hpp (tuning runs), compare_report.hpp
// (comparisons) and gains_file.hpp (a gain file from a tuning result).
#pragma once

#include "sltune/io/compare_report.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/tune_report.hpp"
