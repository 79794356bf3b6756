# temporal
