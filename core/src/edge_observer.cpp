#include "bpe/core/edge_observer.hpp"
