//! The paper's studies: the comparison of Section 3.2 and the window-size
//! study of Section 3.1.
