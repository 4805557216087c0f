/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Solvers of the joint-force system of one fibre (thesis 2.27, appendix C;
    docs/model.md section 6), a block-tridiagonal system of n = N-1 vector
    equations with 3x3 blocks, zero-based here:

        Q_k X_{k-1} + S_k X_k + T_k X_{k+1} = V_k,   k = 0 .. n-1

    (Q_0 and T_{n-1} are not used). Row k is joint j = k+1 of the model.

    - solveBlockTridiagonal: block Thomas elimination, O(n), no allocation.
    - solveSymmetricBlockTridiagonal: the same elimination for the case of
      the fibre model, where every block is symmetric and Q_k = T_{k-1}
      (docs/model.md section 6): six coefficients per block, the Schur
      complements S'_k stay symmetric.
    - TikhonovSolver: the dense 3n system A x = V replaced by
      (A^T A + alpha^2 I) x = A^T V, alpha = relativeAlpha max|A_ab|
      (appendix C), solved by LU with partial pivoting; for comparison only.

SourceFiles
    blockTridiagonal.cpp

\*---------------------------------------------------------------------------*/

#ifndef foamfiber_blockTridiagonal_hpp
#define foamfiber_blockTridiagonal_hpp

#include "fiberTypes.hpp"
#include "smallTensors.hpp"

#include <Eigen/Dense>

namespace foamfiber
{

//- Block Thomas elimination (docs/model.md section 6, "direct"):
//      S'_0 = S_0, V'_0 = V_0
//      k = 1..n-1: L = Q_k S'_{k-1}^{-1}, S'_k = S_k - L T_{k-1},
//                  V'_k = V_k - L V'_{k-1}
//      X_{n-1} = S'_{n-1}^{-1} V'_{n-1},
//      k = n-2..0: X_k = S'_k^{-1} (V'_k - T_k X_{k+1})
//  The caller provides the work arrays SinvWork (n blocks: S'_k^{-1}) and
//  VWork (n vectors: V'_k). X may alias V. n = 0 is a no-op.
void solveBlockTridiagonal
(
    int n,
    const Mat3* Q,
    const Mat3* S,
    const Mat3* T,
    const Vec3* V,
    Vec3* X,
    Mat3* SinvWork,
    Vec3* VWork
);


//- Block Thomas elimination as above for symmetric blocks with
//  Q_k = T_{k-1} = O_{k-1} (O: n-1 off-diagonal blocks, D: n diagonal
//  blocks S_k):
//      L = O_{k-1} D'_{k-1}^{-1},  D'_k = D_k - L O_{k-1},
//      V'_k = V_k - L V'_{k-1},
//      X_{n-1} = D'_{n-1}^{-1} V'_{n-1},
//      X_k = D'_k^{-1} (V'_k - O_k X_{k+1})
//  DinvWork (n) and VWork (n) are work arrays; X may alias V.
void solveSymmetricBlockTridiagonal
(
    int n,
    const small::Sym3* D,
    const small::Sym3* O,
    const small::V3* V,
    small::V3* X,
    small::Sym3* DinvWork,
    small::V3* VWork
);


//- Assemble the dense 3n x 3n matrix of the block-tridiagonal system
//  (resizes A if needed).
void assembleBlockTridiagonal
(
    int n,
    const Mat3* Q,
    const Mat3* S,
    const Mat3* T,
    Eigen::MatrixXd& A
);


//- Dense Tikhonov-regularised solve (thesis appendix C, docs/model.md
//  section 6, "tikhonov"):
//      (A^T A + alpha^2 I) x = A^T V,   alpha = relativeAlpha max_ab |A_ab|
//  Work arrays are kept between calls; they are reallocated only when the
//  system size changes.
class TikhonovSolver
{
public:

    TikhonovSolver();

    //- Size the work arrays for n block rows
    void reserve(int n);

    //- Solve; returns the absolute alpha used
    double solve
    (
        int n,
        const Mat3* Q,
        const Mat3* S,
        const Mat3* T,
        const Vec3* V,
        double relativeAlpha,
        Vec3* X
    );

private:

    int n_;
    Eigen::MatrixXd A_;
    Eigen::MatrixXd normal_;
    Eigen::VectorXd b_;
    Eigen::VectorXd rhs_;
    Eigen::VectorXd x_;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

} // End namespace foamfiber

#endif

// ************************************************************************* //
