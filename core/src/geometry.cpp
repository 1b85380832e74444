#include "bpe/core/geometry.hpp"
