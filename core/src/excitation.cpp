#include "bpe/core/excitation.hpp"
