#include "bpe/core/noise.hpp"
