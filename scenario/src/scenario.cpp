#include "bpe/scenario/scenario.hpp"
