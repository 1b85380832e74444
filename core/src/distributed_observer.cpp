#include "bpe/core/distributed_observer.hpp"
