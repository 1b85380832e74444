#include "bpe/core/integrator.hpp"
