#include "bpe/core/trajectory.hpp"
