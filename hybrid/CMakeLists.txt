# hybrid
