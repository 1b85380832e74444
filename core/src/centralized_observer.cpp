#include "bpe/core/centralized_observer.hpp"
