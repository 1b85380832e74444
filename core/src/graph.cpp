#include "bpe/core/graph.hpp"
