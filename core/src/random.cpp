#include "bpe/core/random.hpp"
