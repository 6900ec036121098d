//! Robot and cell collision model (parry3d-f64). Every parry call lives here.
